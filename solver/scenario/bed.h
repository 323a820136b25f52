// Preparation of a packed bed (physics.md §1 "Packed beds"): placement (bed_placement.h), then
// settling under gravity as a dynamic run of RunSimulation with purely elastic, unbreakable
// bonds and the kinetic-energy stop rule (scenario.proto `Settle`); the settled state becomes
// the bed (bed.proto `Bed`), which common/formats/bed_file.h stores.
#pragma once

#include "absl/status/statusor.h"
#include "bpmcal/v1/bed.pb.h"
#include "solver/scenario/run.h"

namespace bpmcal {

struct PreparedBed {
  v1::Bed bed;
  double wall_time_s = 0.0;  // preparation (placement + settling), not part of the bed
  double placement_wall_time_s = 0.0;
  v1::RunFacts settling;  // the settling run's facts (steps, steps/s, threads, ...)
};

// Prepares the bed of `spec`. Steps: ValidateBedSpec; PlaceBed; a dynamic run to
// settling.max_time_s with gravity (0, 0, -g), bond_law.elastic_only = true and
// viscous_ratio = settling.bond_viscous_ratio, Δt = spec.time_step_s or the recommended step of
// the placed scene, domain = the die from -D_a to generation height + D_a, and
// Settle{threshold, min_time, check_interval}. The bed's scene is the final state with
// velocities and spins set to zero (the bed at rest) and the bond law of spec.base (the
// settling law is not kept). Bond rest lengths are those of the generated beads; the bonds'
// shear, twist and bending history from settling is not kept (a bed file stores positions only;
// under the weight of a bead these are ~1e-6 strains). Facts: H0 = highest particle top above
// the floor, the 95th percentile of particle tops (nearest rank), settled, time, steps, the
// final kinetic energy per particle.
// Errors: ValidateBedSpec's INVALID_ARGUMENT, placement's FAILED_PRECONDITION, RunSimulation's
// (ABORTED when a particle leaves the die: the settling diverged; CANCELLED). `options` as for
// RunSimulation (threads, progress, cancellation). Deterministic: the same spec gives the same
// bed bits on the CPU backend with any thread count. Thread-safe.
absl::StatusOr<PreparedBed> PrepareBed(const v1::BedSpec& spec, const RunOptions& options = {});

// H0 and the 95th percentile [m] of particle tops z_i + r_i above z = 0 of `scene`.
struct BedHeights {
  double max_m = 0.0;
  double p95_m = 0.0;
};
BedHeights MeasureBedHeights(const v1::Scene& scene);

}  // namespace bpmcal
