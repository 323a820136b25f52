#include "common/experiment/csv.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"

namespace bpmcal::experiment {
namespace {

absl::Status Error(absl::string_view file, int line, absl::string_view reason) {
  return absl::InvalidArgumentError(absl::StrCat(file, ":", line, ": ", reason));
}

// Splits one line at `delimiter` outside double quotes; fields trimmed, quotes removed ("" inside
// quotes is one quote).
std::vector<std::string> SplitLine(absl::string_view line, char delimiter) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == '"') {
      if (quoted && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else {
        quoted = !quoted;
      }
    } else if (c == delimiter && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  for (std::string& f : fields) absl::StripAsciiWhitespace(&f);
  return fields;
}

}  // namespace

absl::StatusOr<CsvTable> ParseCsv(absl::string_view text, absl::string_view file, char delimiter) {
  if (delimiter != '\0' && delimiter != ',' && delimiter != ';') {
    return absl::InvalidArgumentError(absl::StrCat(
        file, ": delimiter must be \",\" or \";\", not \"", std::string(1, delimiter), "\""));
  }
  if (absl::StartsWith(text, "\xEF\xBB\xBF")) text.remove_prefix(3);
  CsvTable table;
  int line_no = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (absl::StripAsciiWhitespace(line).empty()) continue;
    if (table.header_line == 0) {
      if (delimiter == '\0') {
        const auto commas = std::count(line.begin(), line.end(), ',');
        const auto semicolons = std::count(line.begin(), line.end(), ';');
        delimiter = semicolons > commas ? ';' : ',';
      }
      table.delimiter = delimiter;
      table.header_line = line_no;
      table.header = SplitLine(line, delimiter);
      continue;
    }
    table.rows.push_back(CsvRow{line_no, SplitLine(line, delimiter)});
  }
  if (table.header_line == 0)
    return Error(file, std::max(line_no, 1), "no header line (empty file)");
  return table;
}

absl::StatusOr<int> FindColumn(const CsvTable& table, absl::string_view name,
                               absl::string_view file) {
  const absl::string_view wanted = absl::StripAsciiWhitespace(name);
  for (size_t i = 0; i < table.header.size(); ++i) {
    if (absl::EqualsIgnoreCase(table.header[i], wanted)) return static_cast<int>(i);
  }
  return Error(file, table.header_line,
               absl::StrCat("missing column \"", wanted,
                            "\" (columns: ", absl::StrJoin(table.header, ", "), ")"));
}

absl::StatusOr<double> NumberField(const CsvTable& table, const CsvRow& row, int column,
                                   absl::string_view file) {
  const std::string& name = table.header[column];
  if (column >= static_cast<int>(row.fields.size()) || row.fields[column].empty()) {
    return Error(file, row.line, absl::StrCat("column \"", name, "\": missing field"));
  }
  std::string text = row.fields[column];
  if (table.delimiter == ';' && !absl::StrContains(text, '.')) {
    std::replace(text.begin(), text.end(), ',', '.');
  }
  double v = 0.0;
  if (!absl::SimpleAtod(text, &v) || !std::isfinite(v)) {
    return Error(file, row.line,
                 absl::StrCat("column \"", name, "\": not a number: \"", row.fields[column], "\""));
  }
  return v;
}

}  // namespace bpmcal::experiment
