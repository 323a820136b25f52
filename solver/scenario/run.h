// The solver's public entry point: run one simulation described by one protobuf message.
//
// Contract
// - RunSimulation is a pure function of (spec, backend, thread count does NOT matter):
//   the same spec gives the same bits on the CPU backend with any number of threads.
// - Units: SI throughout (see proto/bpmcal/v1/*.proto).
// - Errors: INVALID_ARGUMENT for a bad spec (message names the field path, e.g.
//   "scene.particles[3].radius_m: must be > 0"); FAILED_PRECONDITION for a time step above
//   the stability limit (message gives dt, the limit and how to force it); ABORTED for a
//   divergence (message names the step, model time and cause: non-finite state or a particle
//   leaving the domain); CANCELLED when options.cancelled() returned true.
// - Thread safety: independent calls may run concurrently on different threads; callbacks are
//   invoked on the calling thread, never concurrently with each other.
// - No exception escapes.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scenario.pb.h"
#include "common/formats/validate.h"  // ValidateSpec, RecommendedTimeStep
#include "solver/backend/backend.h"

namespace bpmcal {

struct RunProgress {
  std::uint64_t steps = 0;
  double model_time_s = 0.0;
  double fraction = 0.0;  // 0..1 of the nearest stop rule (or end time)
  double steps_per_s = 0.0;
  double piston_force_n = 0.0;  // compaction only
  double displacement_m = 0.0;  // compaction only
  // While an agglomerate is generated (before step 0): packing sweeps done and the limit.
  std::uint32_t packing_sweeps = 0;
  std::uint32_t packing_max_sweeps = 0;
};

// A wall at the snapshot's time: a plane (point, unit normal towards the particles) or a
// vertical cylinder (axis through point.x, point.y; radius).
struct SnapshotWall {
  bool cylinder = false;
  double point_m[3] = {0, 0, 0};
  double normal[3] = {0, 0, 0};
  double radius_m = 0.0;
};

// One snapshot for VTK output: borrowed views, valid only during the callback.
struct Snapshot {
  std::uint64_t step = 0;
  double time_s = 0.0;
  std::size_t particle_count = 0;
  const double* position_xyz = nullptr;  // 3 * particle_count
  const double* velocity_xyz = nullptr;  // 3 * particle_count, synchronised with positions
  const double* force_xyz = nullptr;     // 3 * particle_count
  const double* radius = nullptr;        // particle_count
  const std::uint32_t* agglomerate = nullptr;
  std::size_t bond_count = 0;                // bonds not removed
  const std::uint32_t* bond_ij = nullptr;    // 2 * bond_count particle indices
  const std::uint8_t* bond_state = nullptr;  // bpmcal::v1::BondState values
  const double* bond_normal_stress_pa = nullptr;
  std::vector<SnapshotWall> walls;  // the scene's walls, moved to time_s
  bool final = false;               // the state at the stop (taken off the interval)
};

struct RunOptions {
  // Upper bound of the OpenMP team (0 = the usable cores); the team is
  // ThreadsForRun(threads, particles + bonds) (threads.h): a tiny scene runs on one thread.
  // facts.threads reports the count used. The result does not depend on it.
  int threads = 0;
  // Tests and benchmarks only: use exactly `threads` (> 0), even above the cores or the size
  // rule, to exercise a team size (determinism tests, scaling benchmarks).
  bool exact_threads = false;
  std::function<void(const RunProgress&)> on_progress;  // every outputs.progress_interval_steps
  std::function<bool()> cancelled;  // polled with on_progress and during agglomerate packing
  // Every outputs.vtk_interval_s from t = 0, and once more at the stop (final = true) unless
  // the last interval snapshot fell on it.
  std::function<void(const Snapshot&)> on_snapshot;
  // The backend to run on; empty: the CPU backend (CreateCpuBackend with the team above).
  // Injected by the caller so scenario/ links no GPU code (the CLI and worker pass
  // CreateCudaBackend for --backend cuda). Results then carry that backend's name and device.
  std::function<absl::StatusOr<std::unique_ptr<Backend>>(const SystemSpec&, const BackendOptions&)>
      backend;
};

// Expands scene.agglomerate (if set) into particles and bonds; returns the scene to simulate
// and fills `stats` (may be null). Deterministic by the agglomerate seed.
absl::StatusOr<v1::Scene> PrepareScene(const v1::Scene& scene, v1::StructureStats* stats);

absl::StatusOr<v1::SimulationResult> RunSimulation(const v1::SimulationSpec& spec,
                                                   const RunOptions& options = {});

}  // namespace bpmcal
