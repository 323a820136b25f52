// The CPU backend behind JobRunner: a thin adapter over RunSolverJobs with the CPU batch
// (CreateCpuBatch, solver/scenario/batch.h).
#include <unistd.h>

#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/base/version.h"
#include "solver/scenario/run.h"
#include "solver/scenario/threads.h"
#include "worker/job_runner.h"
#include "worker/solver_job.h"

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
    // A CPU batch advances its members one after the other: no speed to gain, each member runs
    // at 1/K of its lone speed while the others run (docs/service.md "Batches").
    caps.set_max_batch(1);
    caps.set_version(CodeVersion());
    return caps;
  }

  using JobRunner::RunBatch;
  void RunBatch(const std::vector<v1::SimulationSpec>& specs,
                const std::vector<RunControl>& controls,
                const MemberOutcomeSink& on_outcome) override {
    RunOptions options;
    options.threads = threads_;
    RunSolverJobs(specs, controls, options, /*make_batch=*/nullptr, on_outcome);  // CreateCpuBatch
  }

 private:
  const int threads_;
};

}  // namespace

std::unique_ptr<JobRunner> MakeCpuJobRunner(int threads) {
  return std::make_unique<CpuJobRunner>(threads);
}

}  // namespace bpmcal::worker
