#include "worker/solver_job.h"

#include <exception>
#include <memory>
#include <utility>

#include "absl/strings/str_cat.h"
#include "spdlog/spdlog.h"
#include "worker/vtk_series.h"

namespace bpmcal::worker {

std::vector<absl::StatusOr<v1::SimulationResult>> RunSolverJobs(
    const std::vector<v1::SimulationSpec>& specs, const std::vector<RunControl>& controls,
    const RunOptions& options, const BatchFactory& make_batch) {
  const std::size_t n = specs.size();
  if (controls.size() != n) {
    return std::vector<absl::StatusOr<v1::SimulationResult>>(
        n, absl::InvalidArgumentError(
               absl::StrCat("RunSolverJobs: ", controls.size(), " controls for ", n, " specs")));
  }
  std::vector<MemberCallbacks> members(n);
  std::vector<std::unique_ptr<VtkSeries>> vtk(n);  // a member's series, when it asks for one
  for (std::size_t k = 0; k < n; ++k) {
    const RunControl& control = controls[k];
    if (control.on_progress) {
      members[k].on_progress = [&control](const RunProgress& p) {
        v1::JobProgress progress;
        progress.set_fraction(p.fraction);
        progress.set_model_time_s(p.model_time_s);
        progress.set_steps_per_s(p.steps_per_s);
        progress.set_steps(p.steps);
        control.on_progress(progress);
      };
    }
    members[k].cancelled = control.cancelled;
    if (control.on_file && control.file_budget_bytes > 0 &&
        specs[k].scenario().outputs().vtk_interval_s() > 0.0) {
      vtk[k] = std::make_unique<VtkSeries>(control.file_budget_bytes);
      members[k].on_snapshot = [series = vtk[k].get()](const Snapshot& s) { series->Add(s); };
    }
  }
  RunOptions shared = options;  // threads and backend; the callbacks are the members'
  shared.on_progress = nullptr;
  shared.cancelled = nullptr;
  shared.on_snapshot = nullptr;
  // run.h promises no exception escapes; guard anyway (e.g. std::bad_alloc in a huge
  // scene) so that the jobs fail instead of the worker.
  try {
    std::vector<absl::StatusOr<v1::SimulationResult>> results =
        RunSimulationBatch(specs, shared, make_batch, members);
    for (std::size_t k = 0; k < n; ++k) {
      if (!results[k].ok() || !vtk[k]) continue;
      if (vtk[k]->dropped() > 0) {
        spdlog::warn(
            "event=vtk_over_budget {} kept={} dropped={} budget_bytes={} (the first snapshots "
            "and the last state are kept; raise --vtk-mib or outputs.vtk_interval_s)",
            controls[k].log_context, vtk[k]->kept(), vtk[k]->dropped(),
            controls[k].file_budget_bytes);
      }
      for (JobFile& f : vtk[k]->Finish()) controls[k].on_file(std::move(f));
    }
    return results;
  } catch (const std::exception& e) {
    return std::vector<absl::StatusOr<v1::SimulationResult>>(
        n, absl::InternalError(absl::StrCat("solver threw: ", e.what())));
  } catch (...) {
    return std::vector<absl::StatusOr<v1::SimulationResult>>(
        n, absl::InternalError("solver threw an unknown exception"));
  }
}

}  // namespace bpmcal::worker
