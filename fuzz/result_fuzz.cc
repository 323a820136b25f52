// Fuzz target: the binary reader of stored results. A result arrives as bytes from a worker
// (CompleteJob) and is read back from the database (GetJobResult, the CLI's writers); this
// target parses arbitrary bytes as a SimulationResult and runs the checks the worker and the
// coordinator apply before a result is accepted (common/formats/result_checks.h).
// Properties beyond "no crash, no leak, no UB":
// - a refusal of a non-finite value names the field ("result....");
// - a result that passes CheckResultFinite serializes and parses back to the same bytes.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "google/protobuf/stubs/logging.h"

#include "common/formats/result_checks.h"

// Protobuf logs every malformed input it parses (e.g. invalid UTF-8 in a string field) to
// stderr; at thousands of inputs a second that is most of the time spent. Refusals are checked
// through the returned statuses instead.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  bpmcal::v1::SimulationResult result;
  if (!result.ParseFromArray(data, static_cast<int>(size))) return 0;
  const absl::Status finite = bpmcal::CheckResultFinite(result);
  if (!finite.ok()) {
    if (std::string(finite.message()).rfind("result.", 0) != 0) {
      std::fprintf(stderr, "refusal does not name a field: %s\n",
                   std::string(finite.message()).c_str());
      std::abort();
    }
    return 0;
  }
  (void)bpmcal::CheckResultSize(result, 1 << 20);
  const std::string bytes = result.SerializeAsString();
  bpmcal::v1::SimulationResult again;
  if (!again.ParseFromString(bytes) || again.SerializeAsString() != bytes) {
    std::fprintf(stderr, "serialize/parse round trip differs\n");
    std::abort();
  }
  return 0;
}
