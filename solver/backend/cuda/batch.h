// CUDA batch mode: many independent small scenes ("members") on one GPU, one persistent thread
// block each (batch_kernel.cu). Each member is the CPU backend's system (backend/cpu/system.h)
// step for step: same state layout, same neighbour rule, same fixed summation order, the same
// solver/model/ laws, so a member follows the CPU's bits, and its bits never depend on the
// batch it runs in (no member reads another's memory; no offsets enter any arithmetic).
//
// Host round trips: none inside a launch. Run() launches once; every running member advances
// until it has done its request's max_steps, one of its wall-force watches fired, it diverged
// or a neighbour list ran full, whichever comes first; then the member states (a few hundred
// bytes each) come back. Everything else the host reads is scheduled by step number, so the
// host's view is never stale at the steps it reads (docs/gpu.md "Staleness").
//
// Precision: double everywhere (positions, bond vectors, laws, histories); docs/gpu.md.
//
// Thread safety: one thread at a time per CudaBatch. Errors: absl::Status; no exceptions.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "solver/backend/cuda/batch_layout.h"
#include "solver/model/system_spec.h"

namespace bpmcal::cuda {

// What one member does in one Run: up to max_steps steps (0: stay), ending early after the
// first step on which a watch fires (at most kMaxWatches).
struct MemberRequest {
  std::uint64_t max_steps = 0;
  std::vector<DevWatch> watches;
};

struct BatchOptions {
  int device = 0;
  std::uint32_t neighbors_per_particle = 48;  // both sides of every listed pair
  std::uint32_t pairs_per_particle = 24;      // capacity of the pair list / particle
  bool shared_memory = true;                  // hold particle state in shared memory if it fits
  // Kernel variant: 1 = up to 255 registers a thread (one member per SM at a time), 2 = 128
  // registers (two per SM, some register spills). The bits do not depend on it.
  int blocks_per_sm = 1;
  // Large-scene mode: exactly one member, run by the whole device (every SM, one cooperatively
  // launched grid, grid.sync() between the step's phases; docs/gpu.md). Particle state stays in
  // global memory; the rebuild bins particles in a cell grid. Same bits as batch mode.
  bool large_scene = false;
};

struct DeviceInfo {
  std::string name;
  std::uint64_t total_bytes = 0, free_bytes = 0;
  int multiprocessors = 0;
};
// The device's name and memory; UNAVAILABLE without a driver or device.
absl::StatusOr<DeviceInfo> QueryDevice(int device);

// Device bytes a member takes under `options` (the accounting Create checks); in large-scene
// mode add LargeSceneExtraBytes (large_plan.h) for the grid Create launches.
std::uint64_t MemberDeviceBytes(const SystemSpec& m, const BatchOptions& options);

class CudaBatch {
 public:
  // Uploads the members (SystemSpecs with their run part set: Δt, skin, domain; not retained)
  // and evaluates the loads at t = 0 (CpuSystem::Create's initial build).
  // INVALID_ARGUMENT for a bad member (bad indices, too many walls, empty, ...) or for
  // large_scene with more than one member;
  // RESOURCE_EXHAUSTED when the batch does not fit the device's free memory (message gives the
  // bytes per member and the largest batch that fits); UNAVAILABLE without a device (or, for
  // large_scene, a device that cannot launch cooperatively).
  static absl::StatusOr<std::unique_ptr<CudaBatch>> Create(
      const std::vector<const SystemSpec*>& members, const BatchOptions& options = {});
  ~CudaBatch();
  CudaBatch(const CudaBatch&) = delete;
  CudaBatch& operator=(const CudaBatch&) = delete;

  // One launch: each running member m follows requests[m] (requests.size() == size()), see
  // the header note. Blocks until done; reads back the states. INVALID_ARGUMENT for a bad
  // request; a CUDA error is INTERNAL (the batch is then unusable).
  absl::Status Run(const std::vector<MemberRequest>& requests);

  std::size_t size() const { return members_.size(); }
  const MemberState& state(std::size_t m) const { return states_[m]; }
  double time(std::size_t m) const { return states_[m].steps * members_[m].dt; }
  // Force of the particles on wall w of member m at its current step [N].
  Vec3 wall_force(std::size_t m, std::size_t w) const { return states_[m].wall_force[w]; }
  // A human-readable reason for a member that is not running or stopped.
  std::string Failure(std::size_t m) const;

  // Current particle state of member m (positions, velocities, spins, forces).
  absl::Status ReadParticles(std::size_t m, std::vector<Vec3>* x, std::vector<Vec3>* v,
                             std::vector<Vec3>* w, std::vector<Vec3>* f) const;
  // Bond states (kBond* values) and normal stresses σ [Pa] of member m.
  absl::Status ReadBonds(std::size_t m, std::vector<std::uint8_t>* state,
                         std::vector<double>* stress) const;
  // Everything a host reader needs of member m at its current step (one copy per array).
  struct HostState {
    std::vector<Vec3> x, v, w, f, m;        // particles
    std::vector<BondHistory> bond_history;  // bonds
    std::vector<double> bond_stress;
    std::vector<Vec3> bond_f, bond_mi, bond_mj;       // loads on i (on j: −f) and moments
    std::vector<std::uint32_t> pair_i, pair_j;        // live pair list, ascending (i, j)
    std::vector<std::uint8_t> pair_flags;             // bit 0: touched at the last evaluation
    std::vector<Vec3> pair_spring, pair_fi, pair_mi;  // tangential spring, loads on i
    std::vector<std::uint8_t> wall_listed;            // [w n + i]
    std::vector<Vec3> wall_spring, wall_f, wall_m;    // [w n + i]
  };
  absl::Status ReadMember(std::size_t m, HostState* out) const;
  std::uint64_t device_bytes() const { return bytes_; }
  bool uses_shared_memory(std::size_t m) const { return members_[m].use_shared != 0; }
  bool large_scene() const { return grid_blocks_ > 0; }
  int grid_blocks() const { return grid_blocks_; }  // large-scene grid (0 in batch mode)

 private:
  CudaBatch() = default;
  int Launch(bool init);  // the batch or large-scene kernel on the stream; a cudaError_t
  struct Buffers;
  std::unique_ptr<Buffers> buf_;
  std::vector<MemberDesc> members_;
  std::vector<MemberState> states_;
  MemberState* pinned_states_ = nullptr;  // page-locked copy target
  int shared_bytes_ = 0;
  int blocks_per_sm_ = 1;
  int grid_blocks_ = 0;
  std::uint64_t bytes_ = 0;
};

}  // namespace bpmcal::cuda
