// Resource limits of a SimulationSpec and the memory a run of it needs (issue 7 items 1-3).
//
// Every resource a spec can ask for has a limit here, checked by ValidateSpec before anything
// is allocated or generated, so a small spec file cannot make a worker allocate gigabytes:
// materials (the n² contact table), walls, particles (explicit or generated), bonds, output
// times, recorded particle states, bond-statistics samples, histogram bins, curve points and
// the estimated size of the result message (VTK snapshots: see kMaxSnapshots).
// docs/scene-format.md "Limits" lists the same numbers.
//
// Proto-only (part of bpmcal_formats, no solver code), so the coordinator, the worker and the
// CLI can all call it. An agglomerate's particle count and its bound (kMaxAgglomerateParticles)
// come from agglomerate_params.h, the one place its parameters are resolved. Cost: O(particles)
// (one pass over the explicit particles for the bed height); no agglomerate is generated. Thread
// safety: pure functions.
#pragma once

#include <cstdint>

#include "absl/status/status.h"
#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scenario.pb.h"

namespace bpmcal {

inline constexpr std::uint32_t kMaxMaterials = 256;  // contact table: 256² × 48 B = 3 MiB
inline constexpr std::uint32_t kMaxWalls = 1024;
inline constexpr std::uint64_t kMaxParticles = 2'000'000;  // explicit or generated
inline constexpr std::uint64_t kMaxBonds = 12'000'000;
inline constexpr std::uint64_t kMaxOutputTimes = 10'000;
// Output times × recorded particles: each state is ~150 B serialized.
inline constexpr std::uint64_t kMaxRecordedStates = 200'000;
inline constexpr std::uint64_t kMaxBondStatsSamples = 100'000;
inline constexpr std::uint32_t kMaxHistogramBins = 10'000;
inline constexpr std::uint64_t kMaxHistogramCounts = 10'000'000;  // samples × bins
// VTK snapshots are written (and freed) one by one, only by `bpmcal-sim run --vtk`, never by a
// worker: bpmcal-sim checks this bound when --vtk is given; ValidateSpec does not.
inline constexpr std::uint64_t kMaxSnapshots = 10'000;
inline constexpr std::uint32_t kMaxCurvePoints = 100'000;
// A result must fit one CompleteJob message (gRPC limit 64 MiB on both ends) with room for
// the envelope and the estimate's slack.
inline constexpr std::uint64_t kMaxResultBytes = 48ull << 20;

// What a run of a spec is expected to produce and need. Counts are upper bounds where the
// run may stop early (a force stop rule); bytes are coarse over-estimates (see limits.cc for
// the per-item costs and where they come from).
struct ResourceEstimate {
  std::uint64_t particles = 0;  // explicit, or implied by the agglomerate parameters
  std::uint64_t bonds = 0;      // explicit, or ~6 per generated particle
  std::uint64_t bond_stats_samples = 0;
  std::uint64_t recorded_states = 0;  // output times × recorded particles
  std::uint64_t snapshots = 0;
  std::uint64_t curve_points = 0;
  std::uint64_t result_bytes = 0;  // serialized SimulationResult
  std::uint64_t memory_bytes = 0;  // peak resident memory of a worker running it
  // The part of memory_bytes that is the worker process itself (code, thread stacks, gRPC
  // buffers), shared by the jobs of one batch: a further member adds memory_bytes − this.
  std::uint64_t process_bytes = 0;
};

// Model time [s] a run of `scenario` is expected to take: a dynamic run's end_time_s; else
// stop.max_time_s when set; else a compaction's piston travel, initial_gap_m plus the bed
// height (or stop.max_displacement_m when smaller), at piston_velocity_m_s; 0 when none applies
// or the velocity is not > 0. An upper bound except for a force-only stop. Used by
// RunSimulation (default output intervals, domain margin) and by EstimateResources, so both
// count the same samples. Pure.
double ExpectedRunDuration(const v1::Scenario& scenario, double bed_height_m, double initial_gap_m);

// Fills the estimate for a spec. The spec need not be valid: non-finite or negative inputs
// give counts clamped to UINT64_MAX / 2 rather than undefined behaviour, so the caller can
// compare them with limits.
ResourceEstimate EstimateResources(const v1::SimulationSpec& spec);

// OK, or INVALID_ARGUMENT naming the field and the limit, e.g.
// "scene.materials: 10000 materials, more than the limit 256". Called by ValidateSpec.
absl::Status CheckResourceLimits(const v1::SimulationSpec& spec);

}  // namespace bpmcal
