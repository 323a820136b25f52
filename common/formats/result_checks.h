// Checks of a SimulationResult before it is uploaded (worker) and before it is recorded
// (coordinator's CompleteJob): issue 7 items 1 and 5.
//
// Proto-only (bpmcal_proto + Abseil); thread-safe pure functions.
#pragma once

#include <cstdint>

#include "absl/status/status.h"
#include "bpmcal/v1/result.pb.h"

namespace bpmcal {

// OK when every double and float field of the result (any depth, repeated included) is
// finite; else INVALID_ARGUMENT naming the first bad field in the order of the proto's field
// numbers, e.g. "result.curve[12].piston_force_n: not finite (inf)". O(size of the result).
absl::Status CheckResultFinite(const v1::SimulationResult& result);

// OK when the serialized result is at most `max_bytes`; else RESOURCE_EXHAUSTED with the size,
// the limit and what to reduce. Computes the size without serializing (ByteSizeLong).
absl::Status CheckResultSize(const v1::SimulationResult& result, std::uint64_t max_bytes);

}  // namespace bpmcal
