#include "worker/solver_job.h"

#include <exception>
#include <functional>
#include <memory>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/base/version.h"
#include "common/formats/bed_file.h"
#include "common/formats/sha256.h"
#include "solver/scenario/bed.h"
#include "spdlog/spdlog.h"
#include "worker/vtk_series.h"

namespace bpmcal::worker {

namespace {

// The solver's progress as the job's (null when the control takes none); `control` must
// outlive the returned function.
std::function<void(const RunProgress&)> ProgressOf(const RunControl& control) {
  if (!control.on_progress) return nullptr;
  return [&control](const RunProgress& p) {
    v1::JobProgress progress;
    progress.set_fraction(p.fraction);
    progress.set_model_time_s(p.model_time_s);
    progress.set_steps_per_s(p.steps_per_s);
    progress.set_steps(p.steps);
    control.on_progress(progress);
  };
}

// A bed preparation settles on the worker's backend (a GPU worker settles the paper's 69,000-
// particle bed on its GPU). The bed's bits are those of that backend; it is prepared once and
// stored, so every trial and every replay of a campaign starts from the same bits
// (docs/campaigns.md "Bed experiments"). No VTK of the settling.
absl::StatusOr<v1::SimulationResult> PrepareBedJob(const v1::BedSpec& recipe,
                                                   const RunControl& control, RunOptions options) {
  options.on_snapshot = nullptr;
  options.on_progress = ProgressOf(control);
  options.cancelled = control.cancelled;
  try {
    absl::StatusOr<PreparedBed> prepared = PrepareBed(recipe, options);
    if (!prepared.ok()) return prepared.status();
    std::string bytes = SerializeBedFile(prepared->bed);
    v1::SimulationResult result;
    result.set_bed_sha256(Sha256Hex(bytes));
    *result.mutable_bed() = prepared->bed.facts();
    *result.mutable_facts() = prepared->settling;
    result.mutable_facts()->set_wall_time_s(prepared->wall_time_s);
    result.mutable_facts()->set_seed(recipe.seed());
    result.mutable_facts()->set_code_version(CodeVersion());
    if (control.on_file)
      control.on_file(JobFile{kBedJobFileName, kBedArtifactKind, std::move(bytes)});
    return result;
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("bed preparation threw: ", e.what()));
  } catch (...) {
    return absl::InternalError("bed preparation threw an unknown exception");
  }
}

}  // namespace

void RunSolverJobs(const std::vector<v1::SimulationSpec>& specs,
                   const std::vector<RunControl>& controls, const RunOptions& options,
                   const BatchFactory& make_batch, const MemberResultSink& on_outcome) {
  const std::size_t n = specs.size();
  if (controls.size() != n) {
    for (std::size_t k = 0; k < n; ++k) {
      on_outcome(k, absl::InvalidArgumentError(absl::StrCat("RunSolverJobs: ", controls.size(),
                                                            " controls for ", n, " specs")));
    }
    return;
  }
  std::vector<bool> handed(n, false);
  const auto hand_over = [&](std::size_t k, absl::StatusOr<v1::SimulationResult> outcome) {
    handed[k] = true;
    on_outcome(k, std::move(outcome));
  };
  // run.h promises no exception escapes; guard anyway (e.g. std::bad_alloc in a huge
  // scene) so that the jobs fail instead of the worker.
  try {
    // Bed preparations run alone, first; the other members go on as one batch.
    std::vector<std::size_t> batched;  // batch member -> k
    for (std::size_t k = 0; k < n; ++k) {
      if (specs[k].has_bed_prepare()) {
        hand_over(k, PrepareBedJob(specs[k].bed_prepare(), controls[k], options));
      } else {
        batched.push_back(k);
      }
    }
    if (batched.empty()) return;
    std::vector<v1::SimulationSpec> subset;  // only when some specs were bed preparations
    if (batched.size() < n) {
      for (std::size_t k : batched) subset.push_back(specs[k]);
    }
    const std::vector<v1::SimulationSpec>& members_specs = batched.size() < n ? subset : specs;
    std::vector<MemberCallbacks> members(batched.size());
    std::vector<std::unique_ptr<VtkSeries>> vtk(batched.size());  // a member's series, if asked
    for (std::size_t i = 0; i < batched.size(); ++i) {
      const RunControl& control = controls[batched[i]];
      members[i].on_progress = ProgressOf(control);
      members[i].cancelled = control.cancelled;
      if (control.on_file && control.file_budget_bytes > 0 &&
          members_specs[i].scenario().outputs().vtk_interval_s() > 0.0) {
        vtk[i] = std::make_unique<VtkSeries>(control.file_budget_bytes);
        members[i].on_snapshot = [series = vtk[i].get()](const Snapshot& s) { series->Add(s); };
      }
    }
    RunOptions shared = options;  // threads and backend; the callbacks are the members'
    shared.on_progress = nullptr;
    shared.cancelled = nullptr;
    shared.on_snapshot = nullptr;
    RunSimulationBatch(
        members_specs, shared, make_batch, members,
        [&](std::size_t i, absl::StatusOr<v1::SimulationResult> outcome) {
          const std::size_t k = batched[i];
          if (outcome.ok() && vtk[i]) {
            if (vtk[i]->dropped() > 0) {
              spdlog::warn(
                  "event=vtk_over_budget {} kept={} dropped={} budget_bytes={} (the first "
                  "snapshots and the last state are kept; raise --vtk-mib or "
                  "outputs.vtk_interval_s)",
                  controls[k].log_context, vtk[i]->kept(), vtk[i]->dropped(),
                  controls[k].file_budget_bytes);
            }
            for (JobFile& f : vtk[i]->Finish()) controls[k].on_file(std::move(f));
          }
          vtk[i].reset();  // its snapshots are no longer needed, whatever the outcome
          hand_over(k, std::move(outcome));
        });
  } catch (const std::exception& e) {
    for (std::size_t k = 0; k < n; ++k) {
      if (!handed[k]) on_outcome(k, absl::InternalError(absl::StrCat("solver threw: ", e.what())));
    }
  } catch (...) {
    for (std::size_t k = 0; k < n; ++k) {
      if (!handed[k]) on_outcome(k, absl::InternalError("solver threw an unknown exception"));
    }
  }
}

}  // namespace bpmcal::worker
