// The CPU backend behind JobRunner: a thin adapter over bpmcal::RunSimulation (run.h).
#include <unistd.h>

#include <exception>
#include <memory>
#include <optional>
#include <string>

#include "absl/strings/str_cat.h"
#include "common/base/version.h"
#include "solver/scenario/run.h"
#include "solver/scenario/threads.h"
#include "spdlog/spdlog.h"
#include "worker/job_runner.h"
#include "worker/vtk_series.h"

namespace bpmcal::worker {
namespace {

class CpuJobRunner final : public JobRunner {
 public:
  // `threads` is the worker's --threads, an upper bound; each job's team is ThreadsForRun
  // (threads.h) of it, the same rule as bpmcal-sim, so a tiny job runs on one thread.
  explicit CpuJobRunner(int threads) : threads_(ThreadLimit(threads)) {}

  v1::Capabilities Capabilities() const override {
    v1::Capabilities caps;
    caps.set_backend(v1::BACKEND_CPU);
    caps.set_device_name(absl::StrCat("cpu, up to ", threads_, " threads"));
    // Device memory of a CPU worker = physical RAM in bytes (sysconf), 0 when unknown.
    const long pages = sysconf(_SC_PHYS_PAGES);
    const long page_size = sysconf(_SC_PAGE_SIZE);
    if (pages > 0 && page_size > 0) {
      caps.set_device_memory_bytes(static_cast<uint64_t>(pages) * static_cast<uint64_t>(page_size));
    }
    caps.set_threads(static_cast<uint32_t>(threads_));
    caps.set_version(CodeVersion());
    return caps;
  }

  absl::StatusOr<v1::SimulationResult> Run(const v1::SimulationSpec& spec,
                                           const RunControl& control) override {
    RunOptions options;
    options.threads = threads_;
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

 private:
  const int threads_;
};

}  // namespace

std::unique_ptr<JobRunner> MakeCpuJobRunner(int threads) {
  return std::make_unique<CpuJobRunner>(threads);
}

}  // namespace bpmcal::worker
