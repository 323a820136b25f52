// Instrument CSV files as SI records of time, distance and force (one per repetition).
#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "bpmcal/v1/experiment.pb.h"

namespace bpmcal::experiment {

// One repetition as read from a CSV, before start detection; SI units.
struct RawRecord {
  std::string source;      // file, and " [COLUMN=VALUE]" with a repetition column
  std::vector<int> lines;  // 1-based line of each point in the file
  std::vector<double> time_s;
  std::vector<double> distance_m;
  std::vector<double> force_n;
};

// Reads the records of one CSV file's text (`file` names it in errors and in RawRecord::source)
// with the columns, units and delimiter of `source` (defaults: Time, Distance, Force; N; mm;
// delimiter detected). With a repetition column, one record per distinct value in order of
// first appearance; otherwise one record. Distances may repeat (instrument resolution) but
// never decrease within a record. INVALID_ARGUMENT "FILE:LINE: reason" for a missing column,
// no data rows, a non-numeric or missing field, or a distance that decreases.
absl::StatusOr<std::vector<RawRecord>> ReadRecords(absl::string_view text, absl::string_view file,
                                                   const v1::ExperimentSource& source);

}  // namespace bpmcal::experiment
