#include "worker/solver_job.h"

#include <exception>
#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "spdlog/spdlog.h"
#include "worker/vtk_series.h"

namespace bpmcal::worker {

absl::StatusOr<v1::SimulationResult> RunSolverJob(const v1::SimulationSpec& spec,
                                                  const RunControl& control, RunOptions options) {
  if (control.on_progress) {
    options.on_progress = [&control](const RunProgress& p) {
      v1::JobProgress progress;
      progress.set_fraction(p.fraction);
      progress.set_model_time_s(p.model_time_s);
      progress.set_steps_per_s(p.steps_per_s);
      progress.set_steps(p.steps);
      control.on_progress(progress);
    };
  }
  if (control.cancelled) options.cancelled = control.cancelled;
  std::optional<VtkSeries> vtk;
  if (control.on_file && control.file_budget_bytes > 0 &&
      spec.scenario().outputs().vtk_interval_s() > 0.0) {
    vtk.emplace(control.file_budget_bytes);
    options.on_snapshot = [&vtk](const Snapshot& s) { vtk->Add(s); };
  }
  // run.h promises no exception escapes; guard anyway (e.g. std::bad_alloc in a huge
  // scene) so that a job fails instead of the worker.
  try {
    absl::StatusOr<v1::SimulationResult> result = RunSimulation(spec, options);
    if (result.ok() && vtk) {
      if (vtk->dropped() > 0) {
        spdlog::warn(
            "event=vtk_over_budget {} kept={} dropped={} budget_bytes={} (the first snapshots "
            "and the last state are kept; raise --vtk-mib or outputs.vtk_interval_s)",
            control.log_context, vtk->kept(), vtk->dropped(), control.file_budget_bytes);
      }
      for (JobFile& f : vtk->Finish()) control.on_file(std::move(f));
    }
    return result;
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("solver threw: ", e.what()));
  } catch (...) {
    return absl::InternalError("solver threw an unknown exception");
  }
}

}  // namespace bpmcal::worker
