// Protocol set-up of one run, the "defaults step" of RunSimulation: validates the spec, prepares
// the scene (agglomerate expansion), adds the compaction plates, checks Δt against the prepared
// scene's stability limit, and resolves everything a backend and the run driver need, once:
// the SystemSpec (Δt, Verlet skin, domain) and the protocol's numbers (plates, bed height, gap,
// expected duration, output schedules).
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scenario.pb.h"
#include "solver/model/system_spec.h"

namespace bpmcal {

struct RunSetup {
  v1::Scene scene;               // as prepared: explicit particles and bonds, plates added
  v1::StructureStats structure;  // of the agglomerate expansion (empty for an explicit scene)
  SystemSpec system;             // resolved; time_step_s, skin_m, domain set
  // Compaction: wall indices of the plates (-1 outside a compaction), initial piston gap [m],
  // bed height H0 [m] (bead: top − bottom plate), piston speed v_p [m/s], trigger force [N].
  int piston = -1, bottom = -1;
  double gap_m = 0.0, height_m = 0.0, piston_velocity_m_s = 0.0, trigger_force_n = 0.0;
  double die_area_m2 = 0.0;        // π D_die²/4, 0 when no die diameter is given
  double duration_s = 0.0;         // expected model time (default intervals, domain margin)
  double stability_limit_s = 0.0;  // of the prepared scene (internal::StabilityLimit)
  double recommended_time_step_s = 0.0;
  // Output schedules with their defaults applied (scenario.proto).
  std::vector<double> histogram_edges_pa;
  double bond_interval_s = 0.0;
  double vtk_interval_s = 0.0;  // 0: no snapshots
  std::uint64_t progress_every_steps = 0;
  double sample_displacement_m = 0.0;
  std::uint32_t max_curve_points = 0;
};

// The set-up of a spec without speed_up (RunSimulation resolves speed_up first). Errors as
// RunSimulation's (run.h): INVALID_ARGUMENT naming the field, FAILED_PRECONDITION for Δt above
// the stability limit. Deterministic; thread-safe.
absl::StatusOr<RunSetup> SetUpRun(const v1::SimulationSpec& spec);

// The SystemSpec of SetUpRun(spec): the resolved, backend-neutral system a backend is created
// from.
absl::StatusOr<SystemSpec> BuildSystemSpec(const v1::SimulationSpec& spec);

}  // namespace bpmcal
