#include "worker/solver_job.h"

#include <exception>
#include <optional>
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

// A bed preparation settles on the worker's backend (a GPU worker settles the paper's 69,000-
// particle bed on its GPU). The bed's bits are those of that backend; it is prepared once and
// stored, so every trial and every replay of a campaign starts from the same bits
// (docs/campaigns.md "Bed experiments"). No VTK of the settling.
absl::StatusOr<v1::SimulationResult> PrepareBedJob(const v1::BedSpec& recipe,
                                                   const RunControl& control, RunOptions options) {
  options.on_snapshot = nullptr;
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
  if (spec.has_bed_prepare()) return PrepareBedJob(spec.bed_prepare(), control, options);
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
