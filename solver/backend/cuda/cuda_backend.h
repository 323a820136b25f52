// The CUDA backend behind the seam's interfaces (solver/backend/backend.h): a BatchBackend of
// many independent scenes on one GPU (batch.h: one persistent thread block per member), and a
// lone Backend (a batch of one).
//
// Advance: one kernel launch for the whole batch per call; each member runs its own request
// (max_steps, wall-force watches checked on the device every step) and stops on its own. A
// member that diverges or whose neighbour list runs full reports diverged_particle >= 0 with
// the cause (for a full list: particle 0 and "neighbour list full ..."); the other members go
// on unaffected. Reads (Particles, BondStats, ReadBonds, ReadContacts, Energies) copy the
// member's state from the device once per step at which they are called; views stay valid until
// the next Advance.
//
// Contract: every SystemSpec satisfies its invariants and has its run part set (Δt, skin,
// domain); it need not outlive the backend. Errors: as CudaBatch::Create (INVALID_ARGUMENT,
// RESOURCE_EXHAUSTED with the bytes needed and free, UNAVAILABLE without a GPU). Thread safety:
// one thread at a time. A CUDA error inside Advance reports every running member as diverged
// with the CUDA message as the cause.
#pragma once

#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "solver/backend/backend.h"
#include "solver/backend/cuda/batch.h"

namespace bpmcal {

absl::StatusOr<std::unique_ptr<BatchBackend>> CreateCudaBatchBackend(
    const std::vector<const SystemSpec*>& specs, const BackendOptions& options,
    const cuda::BatchOptions& batch_options = {});

// A lone scene: a batch of one, in batch mode (one thread block) or large-scene mode (the whole
// device) as options.gpu_mode and ChooseSceneMode (large_plan.h) decide.
absl::StatusOr<std::unique_ptr<Backend>> CreateCudaBackend(const SystemSpec& spec,
                                                           const BackendOptions& options);

}  // namespace bpmcal
