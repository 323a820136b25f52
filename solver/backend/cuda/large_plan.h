// Host logic of the CUDA backend's modes that needs no device (unit-tested everywhere): which
// mode a lone scene gets, and the device memory the large-scene mode adds to a member's.
//
// All functions are pure, thread-safe and total (no bad input: sizes are counts).
#pragma once

#include <cstdint>

#include "solver/backend/backend.h"

namespace bpmcal::cuda {

enum class SceneMode { kBatch, kLargeScene };

// The mode for a lone scene of `particles` particles: `requested` unless kAuto; kAuto gives
// kBatch when its particle state (kSharedBytesPerParticle each) fits `max_shared_bytes`, the
// dynamic shared memory one block can get (MaxSharedBytes; ≤ 0: unknown, then kLargeScene
// above the H100's 1,890 particles), else kLargeScene. Why shared memory decides: a member
// that fits one block's shared memory runs at one SM's speed and leaves the rest of the device
// to other members; a larger one would run on one SM from global memory (~100× too slow for a
// bed), so it gets the whole grid.
SceneMode ChooseSceneMode(GpuMode requested, std::uint64_t particles,
                          std::int64_t max_shared_bytes);

// Cells the large-scene rebuild's grid may use: 2 n + 64 (the grid's edge grows when the
// bounding box would need more; cell_grid.cuh).
std::uint32_t LargeCellCap(std::uint64_t particles);

// Device bytes the large-scene mode adds to MemberDeviceBytes: cell grid (per particle and per
// cell), the grid team's scalars and its scan scratch (grid_blocks + 1 entries) [B].
std::uint64_t LargeSceneExtraBytes(std::uint64_t particles, std::uint64_t grid_blocks);

}  // namespace bpmcal::cuda
