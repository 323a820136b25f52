#include "worker/metrics.h"

#include <chrono>
#include <utility>

#include "common/metrics/metrics.h"

namespace bpmcal::worker {

RunStats::Snapshot RunStats::Read() const {
  std::lock_guard<std::mutex> lock(mu_);
  return s_;
}

class MeteredJobRunner final : public JobRunner {
 public:
  MeteredJobRunner(std::unique_ptr<JobRunner> inner, RunStats* stats)
      : inner_(std::move(inner)), stats_(stats) {}

  v1::Capabilities Capabilities() const override { return inner_->Capabilities(); }

  using JobRunner::RunBatch;
  void RunBatch(const std::vector<v1::SimulationSpec>& specs,
                const std::vector<RunControl>& controls,
                const MemberOutcomeSink& on_outcome) override {
    std::vector<RunControl> metered = controls;
    for (std::size_t k = 0; k < metered.size() && k < controls.size(); ++k) {
      metered[k].on_progress = [this, &control = controls[k]](const v1::JobProgress& p) {
        {
          std::lock_guard<std::mutex> lock(stats_->mu_);
          stats_->s_.steps_per_second = p.steps_per_s();
        }
        if (control.on_progress) control.on_progress(p);
      };
    }
    {
      std::lock_guard<std::mutex> lock(stats_->mu_);
      stats_->s_.running = true;
      ++stats_->s_.batches;
      stats_->s_.batch_members = specs.size();
    }
    const auto start = std::chrono::steady_clock::now();
    // Each member is counted as it is handed over, before the worker reports it.
    inner_->RunBatch(specs, metered,
                     [&](std::size_t k, absl::StatusOr<v1::SimulationResult> outcome) {
                       {
                         std::lock_guard<std::mutex> lock(stats_->mu_);
                         RunStats::Snapshot& s = stats_->s_;
                         if (outcome.ok()) {
                           ++s.runs_succeeded;
                           s.steps += outcome->facts().steps();
                           s.steps_per_second = outcome->facts().steps_per_s();
                         } else if (outcome.status().code() == absl::StatusCode::kCancelled) {
                           ++s.runs_cancelled;
                         } else {
                           ++s.runs_failed;
                         }
                       }
                       on_outcome(k, std::move(outcome));
                     });
    const double busy =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::lock_guard<std::mutex> lock(stats_->mu_);
    stats_->s_.running = false;
    stats_->s_.busy_seconds += busy;
  }

 private:
  std::unique_ptr<JobRunner> inner_;
  RunStats* stats_;
};

std::unique_ptr<JobRunner> MakeMeteredJobRunner(std::unique_ptr<JobRunner> inner, RunStats* stats) {
  return std::make_unique<MeteredJobRunner>(std::move(inner), stats);
}

std::string RenderWorkerMetrics(const RunStats& runs, const WorkerCounters& counters,
                                const v1::Capabilities& caps) {
  const RunStats::Snapshot r = runs.Read();
  metrics::TextWriter out;
  out.Family("bpmcal_worker_runs_total", "counter", "Simulation runs ended, by outcome");
  out.Sample("bpmcal_worker_runs_total", static_cast<double>(r.runs_succeeded),
             {{"outcome", "succeeded"}});
  out.Sample("bpmcal_worker_runs_total", static_cast<double>(r.runs_failed),
             {{"outcome", "failed"}});
  out.Sample("bpmcal_worker_runs_total", static_cast<double>(r.runs_cancelled),
             {{"outcome", "cancelled"}});
  out.Counter("bpmcal_worker_steps_total", "Time steps of the finished successful runs",
              static_cast<double>(r.steps));
  out.Gauge("bpmcal_worker_steps_per_second",
            "Solver speed of the latest progress report or finished run", r.steps_per_second);
  out.Counter("bpmcal_worker_busy_seconds_total", "Wall time spent running simulations",
              r.busy_seconds);
  out.Gauge("bpmcal_worker_busy", "1 while a simulation runs, else 0", r.running ? 1 : 0);
  out.Counter("bpmcal_worker_batches_total", "Batches run (one per AcquireJob with leases to run)",
              static_cast<double>(r.batches));
  out.Gauge("bpmcal_worker_batch_members", "Jobs in the running or latest batch",
            static_cast<double>(r.batch_members));
  out.Counter("bpmcal_worker_reports_completed_total", "CompleteJob calls accepted",
              static_cast<double>(counters.completed.load()));
  out.Counter("bpmcal_worker_reports_failed_total", "FailJob calls sent",
              static_cast<double>(counters.failed.load()));
  out.Counter("bpmcal_worker_leases_abandoned_total", "Leases lost while running",
              static_cast<double>(counters.abandoned.load()));
  out.Counter("bpmcal_worker_registrations_total", "RegisterWorker calls that succeeded",
              static_cast<double>(counters.registrations.load()));
  out.Gauge(
      "bpmcal_worker_gpu_memory_bytes", "Device memory of the GPU (0 for a CPU worker)",
      caps.backend() == v1::BACKEND_CUDA ? static_cast<double>(caps.device_memory_bytes()) : 0.0);
  out.Gauge("bpmcal_worker_threads", "Solver threads", static_cast<double>(caps.threads()));
  return out.text();
}

}  // namespace bpmcal::worker
