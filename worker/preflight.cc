#include "worker/preflight.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/formats/limits.h"
#include "common/formats/result_checks.h"

namespace bpmcal::worker {

absl::Status CheckSpecFitsWorker(const v1::SimulationSpec& spec, std::uint64_t memory_bytes,
                                 std::uint64_t* batch_bytes) {
  if (absl::Status st = CheckResourceLimits(spec); !st.ok()) return st;
  if (memory_bytes == 0) return absl::OkStatus();
  const ResourceEstimate e = EstimateResources(spec);
  const std::uint64_t others = batch_bytes != nullptr ? *batch_bytes : 0;
  // The first member brings the worker process's share; the others add only their own.
  const std::uint64_t adds = others > 0 ? e.memory_bytes - e.process_bytes : e.memory_bytes;
  const double budget = kMemoryHeadroom * static_cast<double>(memory_bytes);
  if (static_cast<double>(adds) + static_cast<double>(others) <= budget) {
    if (batch_bytes != nullptr) *batch_bytes += adds;
    return absl::OkStatus();
  }
  constexpr double kMiB = 1 << 20;
  return absl::ResourceExhaustedError(absl::StrFormat(
      "spec needs ~%.0f MiB (%d particles, %d bonds, result ~%.0f MiB)%s, this worker allows "
      "%.0f MiB (%.0f%% of %.0f MiB)",
      e.memory_bytes / kMiB, e.particles, e.bonds, e.result_bytes / kMiB,
      others > 0 ? absl::StrFormat(" beside ~%.0f MiB of the batch's other jobs", others / kMiB)
                 : std::string(),
      budget / kMiB, 100.0 * kMemoryHeadroom, memory_bytes / kMiB));
}

absl::Status CheckResultForUpload(const v1::SimulationResult& result,
                                  std::uint64_t max_upload_bytes) {
  if (absl::Status st = CheckResultFinite(result); !st.ok()) return st;
  return CheckResultSize(result, max_upload_bytes);
}

}  // namespace bpmcal::worker
