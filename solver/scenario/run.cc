// RunSimulation: protocol set-up and defaults (protocol.h), one CPU Backend
// (solver/backend/backend.h) and the resumable run driver with its stop-rule observer
// (driver.h, observer.h); the outputs are those of physics.md §3.
#include "solver/scenario/run.h"

#include <chrono>
#include <memory>

#include "common/formats/validate.h"
#include "solver/backend/backend.h"
#include "solver/scenario/driver.h"
#include "solver/scenario/protocol.h"
#include "solver/scenario/quasistatic.h"
#include "solver/scenario/threads.h"
#include "solver/structure/agglomerate.h"

namespace bpmcal {

absl::StatusOr<v1::Scene> PrepareScene(const v1::Scene& scene, v1::StructureStats* stats) {
  return ExpandAgglomerate(scene, stats);
}

absl::StatusOr<v1::SimulationResult> RunSimulation(const v1::SimulationSpec& spec,
                                                   const RunOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (auto st = ValidateSpec(spec); !st.ok()) return st;
  if (spec.has_bed_prepare()) {
    return absl::InvalidArgumentError(
        "bed_prepare: a bed preparation runs with PrepareBed (bed.h; bpmcal-sim bed prepare)");
  }
  if (spec.scenario().has_speed_up()) return internal::RunWithSpeedUp(spec, options);
  // Generation is polled for cancel and reports progress (fraction 0, packing sweeps).
  absl::StatusOr<RunSetup> set_up = SetUpRun(spec, internal::PackingControl(options));
  if (!set_up.ok()) return set_up.status();
  // threads.h: the one rule (size, usable cores, the caller's bound); results never depend on it.
  BackendOptions bo;
  bo.threads = options.exact_threads && options.threads > 0
                   ? options.threads
                   : ThreadsForRun(options.threads,
                                   set_up->system.particle_count() + set_up->system.bond_count());
  absl::StatusOr<std::unique_ptr<Backend>> created =
      options.backend ? options.backend(set_up->system, bo) : CreateCpuBackend(set_up->system, bo);
  if (!created.ok()) return created.status();
  Backend& sys = **created;
  internal::RunDriver run(spec, *std::move(set_up), options, wall_start);
  run.Start(sys);
  while (!run.done()) run.OnAdvanced(sys, sys.Advance(run.Request(sys)));
  return run.Finish(sys);
}

}  // namespace bpmcal
