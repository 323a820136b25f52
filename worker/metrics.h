// bpmcal-worker's Prometheus metrics (docs/service.md "Metrics"): a JobRunner decorator that
// measures every batch and run (busy time, batch size, steps, outcome per job, the latest steps/s)
// and the exposition text built from it, the worker's report counters and the runner's
// capabilities.
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include "worker/job_runner.h"
#include "worker/worker.h"

namespace bpmcal::worker {

// What the runs of one process did. Thread-safe (one mutex; touched once per progress
// report, i.e. a few times a second at most).
class RunStats {
 public:
  struct Snapshot {
    uint64_t runs_succeeded = 0;  // the runner returned a result
    uint64_t runs_failed = 0;     // any error status except CANCELLED
    uint64_t runs_cancelled = 0;  // stopped on request (cancel, drain, lease lost)
    uint64_t steps = 0;           // time steps of every run (finished runs: their facts)
    double busy_seconds = 0;      // wall time inside JobRunner::RunBatch, finished batches
    uint64_t batches = 0;         // RunBatch calls (a lone job is a batch of one)
    uint64_t batch_members = 0;   // jobs of the running or latest batch
    double steps_per_second = 0;  // of the latest progress report or finished run; 0 idle
    bool running = false;
  };
  Snapshot Read() const;

 private:
  friend class MeteredJobRunner;
  mutable std::mutex mu_;
  Snapshot s_;  // guarded by mu_
};

// Wraps `inner` (owned): same contract, plus the bookkeeping in `stats` (not owned; must
// outlive the runner).
std::unique_ptr<JobRunner> MakeMeteredJobRunner(std::unique_ptr<JobRunner> inner, RunStats* stats);

// The exposition text (format 0.0.4). `caps` is the runner's Capabilities(): the device
// memory is reported for a CUDA worker, 0 for a CPU worker (its "device memory" is RAM).
std::string RenderWorkerMetrics(const RunStats& runs, const WorkerCounters& counters,
                                const v1::Capabilities& caps);

}  // namespace bpmcal::worker
