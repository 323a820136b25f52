// Instrument CSV files as text tables: delimiter detection, header mapping, numeric fields.
// Errors name the file and the 1-based line: "FILE:LINE: reason".
#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace bpmcal::experiment {

struct CsvRow {
  int line = 0;                     // 1-based line number in the file
  std::vector<std::string> fields;  // trimmed, surrounding double quotes removed
};

struct CsvTable {
  char delimiter = ',';
  int header_line = 0;              // 1-based line of the header
  std::vector<std::string> header;  // trimmed names as written
  std::vector<CsvRow> rows;         // the non-blank lines after the header
};

// Parses `text` (the contents of `file`, named in errors). The header is the first non-blank
// line. `delimiter` is ',' or ';', or '\0' to detect it: the one of the two that occurs more
// often in the header line (',' when neither does). A UTF-8 byte-order mark and CR line ends
// are accepted. Quoted fields may hold the delimiter but not a line break.
// INVALID_ARGUMENT when the text has no header line or a delimiter other than ',' / ';' is given.
absl::StatusOr<CsvTable> ParseCsv(absl::string_view text, absl::string_view file,
                                  char delimiter = '\0');

// Index of the header column named `name`, compared case-insensitively with surrounding spaces
// ignored. INVALID_ARGUMENT "FILE:LINE: missing column "NAME" (columns: ...)" otherwise.
absl::StatusOr<int> FindColumn(const CsvTable& table, absl::string_view name,
                               absl::string_view file);

// Field `column` of `row` as a finite double. With ';' as delimiter a decimal comma ("1,25") is
// read as a decimal point (European instrument exports). INVALID_ARGUMENT
// "FILE:LINE: column "NAME": not a number: "TEXT"" (or "missing field") otherwise.
absl::StatusOr<double> NumberField(const CsvTable& table, const CsvRow& row, int column,
                                   absl::string_view file);

}  // namespace bpmcal::experiment
