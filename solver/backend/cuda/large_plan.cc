#include "solver/backend/cuda/large_plan.h"

#include "solver/backend/cuda/batch_layout.h"

namespace bpmcal::cuda {

SceneMode ChooseSceneMode(GpuMode requested, std::uint64_t particles,
                          std::int64_t max_shared_bytes) {
  if (requested == GpuMode::kBatch) return SceneMode::kBatch;
  if (requested == GpuMode::kLargeScene) return SceneMode::kLargeScene;
  // H100: 227 KB opt-in shared memory per block less the kernel's static use (docs/gpu.md).
  constexpr std::int64_t kH100SharedBytes = 232448 - 2096;
  const std::int64_t limit = max_shared_bytes > 0 ? max_shared_bytes : kH100SharedBytes;
  return particles * kSharedBytesPerParticle <= static_cast<std::uint64_t>(limit)
             ? SceneMode::kBatch
             : SceneMode::kLargeScene;
}

std::uint32_t LargeCellCap(std::uint64_t particles) {
  return static_cast<std::uint32_t>(2 * particles + 64);
}

std::uint64_t LargeSceneExtraBytes(std::uint64_t particles, std::uint64_t grid_blocks) {
  return particles * kLargeBytesPerParticle +
         (static_cast<std::uint64_t>(LargeCellCap(particles)) + 1) * kLargeBytesPerCell +
         (grid_blocks + 1) * kLargeBytesPerBlock + sizeof(TeamVars);
}

}  // namespace bpmcal::cuda
