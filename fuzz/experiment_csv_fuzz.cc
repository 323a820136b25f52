// Fuzz target: the experiment CSV reader (common/experiment: ParseCsv, ReadRecords, then the
// start detection the import runs on each record). The first input byte picks the reader's
// options (delimiter given or detected, force and distance units, a repetition column); the rest
// is the file's text. Properties beyond "no crash, no leak, no UB" (ASan/UBSan/LSan):
// - every refusal names the file (and, past the options, the line): "fuzz.csv:...";
// - every record read has as many times, distances and forces as lines, all finite, and its
//   distance never decreases (ReadRecords' contract);
// - the start detection returns an index inside its record or NOT_FOUND.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "google/protobuf/stubs/logging.h"

#include "common/experiment/records.h"
#include "common/experiment/start_detection.h"

namespace {

[[noreturn]] void Violation(const char* what, const std::string& detail) {
  std::fprintf(stderr, "property violated: %s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

// Protobuf logs every malformed input it parses (e.g. invalid UTF-8 in a string field) to
// stderr; at thousands of inputs a second that is most of the time spent. Refusals are checked
// through the returned statuses instead.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const uint8_t options = data[0];
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  bpmcal::v1::ExperimentSource source;
  static const char* const kDelimiters[] = {"", ",", ";", ""};
  source.set_delimiter(kDelimiters[options & 3]);
  source.set_force_unit(options & 4 ? bpmcal::v1::FORCE_UNIT_GRAM_FORCE
                                    : bpmcal::v1::FORCE_UNIT_NEWTON);
  source.set_distance_unit(options & 8 ? bpmcal::v1::LENGTH_UNIT_MICROMETRE
                                       : bpmcal::v1::LENGTH_UNIT_MILLIMETRE);
  if (options & 16) source.set_repetition_column("Rep");
  absl::StatusOr<std::vector<bpmcal::experiment::RawRecord>> records =
      bpmcal::experiment::ReadRecords(text, "fuzz.csv", source);
  if (!records.ok()) {
    const std::string msg(records.status().message());
    if (msg.rfind("fuzz.csv:", 0) != 0) Violation("refusal does not name the file", msg);
    return 0;
  }
  for (const bpmcal::experiment::RawRecord& r : *records) {
    const size_t n = r.lines.size();
    if (n == 0 || r.time_s.size() != n || r.distance_m.size() != n || r.force_n.size() != n) {
      Violation("record columns differ in length", r.source);
    }
    for (size_t i = 0; i < n; ++i) {
      if (!std::isfinite(r.time_s[i]) || !std::isfinite(r.distance_m[i]) ||
          !std::isfinite(r.force_n[i])) {
        Violation("non-finite value accepted", r.source);
      }
      if (i > 0 && r.distance_m[i] < r.distance_m[i - 1]) {
        Violation("decreasing distance accepted", r.source);
      }
    }
    const size_t window = 1 + (options >> 5);  // 1..8
    absl::StatusOr<size_t> start = bpmcal::experiment::DetectStart(r.force_n, window, window);
    if (start.ok() ? *start >= n : !absl::IsNotFound(start.status())) {
      Violation("start detection out of contract", start.status().ToString());
    }
  }
  return 0;
}
