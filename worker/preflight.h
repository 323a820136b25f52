// Checks a worker makes around a job, so that no spec and no result can kill it (issue 7
// items 1, 2 and 5): before running, the spec's resource limits and its memory estimate
// against what this worker offers; after running, that the result is finite and fits one
// CompleteJob message. Thread-safe pure functions.
#pragma once

#include <cstdint>

#include "absl/status/status.h"
#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scenario.pb.h"

namespace bpmcal::worker {

// Fraction of the worker's memory (Capabilities.device_memory_bytes) one job may need: the
// rest is left to the OS, the worker's own buffers and the upload copy.
inline constexpr double kMemoryHeadroom = 0.8;

// Largest serialized result uploaded: gRPC's 64 MiB message limit (client/connection.cc and
// the coordinator's default) less room for the CompleteJobRequest envelope.
inline constexpr std::uint64_t kDefaultMaxUploadBytes = (64ull << 20) - (64ull << 10);

// Before a run. INVALID_ARGUMENT: the spec exceeds a resource limit (limits.h; permanent).
// RESOURCE_EXHAUSTED: its memory estimate exceeds kMemoryHeadroom × memory_bytes, with both
// numbers in MiB (another worker may have more). memory_bytes = 0 means unknown: not checked.
// batch_bytes (may be null): the estimate of the batch's members accepted before this one, in
// bytes (0: none yet); the spec must fit beside them, and on OK what it adds is added to
// *batch_bytes: its whole estimate for the first member, less the shared process part
// (ResourceEstimate::process_bytes) for the others.
absl::Status CheckSpecFitsWorker(const v1::SimulationSpec& spec, std::uint64_t memory_bytes,
                                 std::uint64_t* batch_bytes = nullptr);

// After a run: INVALID_ARGUMENT naming a non-finite field, or RESOURCE_EXHAUSTED when the
// serialized result exceeds max_upload_bytes. Both are permanent for this spec.
absl::Status CheckResultForUpload(const v1::SimulationResult& result,
                                  std::uint64_t max_upload_bytes);

}  // namespace bpmcal::worker
