// The worker's view of a solver backend: run a batch of SimulationSpecs (one or more jobs a
// single AcquireJob handed out), report each one's progress, stop each when asked. The CPU and
// CUDA runners wrap bpmcal::RunSimulationBatch (solver/scenario/batch.h) through RunSolverJobs
// (solver_job.h); unit tests use a fake.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scenario.pb.h"
#include "bpmcal/v1/service.pb.h"

namespace bpmcal::worker {

// A file a run produced beside its result, for the coordinator's job artifacts
// (PutJobArtifact): VTK snapshots when the spec sets outputs.vtk_interval_s.
struct JobFile {
  std::string name;  // "vtk/<file>" (server/service/artifact_stream.h: CheckJobArtifactName)
  std::string kind;  // "vtk"
  std::string bytes;
};

// Callbacks a runner invokes while one job (one member of a batch) runs; they concern that job
// alone. They are called on the thread that called JobRunner::RunBatch, never concurrently with
// each other or with another member's; any may be empty.
struct RunControl {
  // Progress of the run: fraction of the stop rule in [0, 1], model time in s, steps/s.
  std::function<void(const v1::JobProgress&)> on_progress;
  // Polled by the runner (at its progress interval); true = stop as soon as possible and
  // return CANCELLED.
  std::function<bool()> cancelled;
  // Files of the run, each handed over once complete (a series' index files last). A runner
  // hands over at most file_budget_bytes in all (0 = no files), keeping the run's last state
  // when it must drop some (worker/vtk_series.h). Files of a run that did not succeed are
  // meaningless.
  std::function<void(JobFile)> on_file;
  size_t file_budget_bytes = 0;
  // "worker=... job=... lease=...": the runner's own log lines about this job carry it.
  std::string log_context;
};

// Receives member k's outcome of a JobRunner::RunBatch as soon as member k has ended (see
// RunBatch). Must not throw.
using MemberOutcomeSink =
    std::function<void(std::size_t k, absl::StatusOr<v1::SimulationResult> outcome)>;

class JobRunner {
 public:
  virtual ~JobRunner() = default;

  // What this runner offers the coordinator (backend, device, memory, threads, version) and,
  // in max_batch, the batch size it suggests when the worker's --batch is not given (>= 1).
  // Thread-safe; cheap.
  virtual v1::Capabilities Capabilities() const = 0;

  // Runs specs[k] with controls[k] (controls.size() == specs.size(), else every member's
  // outcome is INVALID_ARGUMENT), as one batch where the backend can, and hands member k's
  // outcome to on_outcome(k, ...) the moment member k has ended, while the others go on:
  // exactly once per member, on the calling thread, never concurrently with any callback of
  // the batch (the members wait meanwhile: hand the outcome on, do not block), member k's files
  // (controls[k].on_file) before it; returns when every member was handed over. An outcome is
  // the member's result or its solver status: INVALID_ARGUMENT / FAILED_PRECONDITION (bad
  // spec), ABORTED (divergence), CANCELLED (controls[k].cancelled() returned true), anything
  // else = an internal/resource failure. A member's outcome and bits do not depend on the
  // others nor on when it is handed over (a diverging or cancelled member fails alone). Must
  // not throw. One call at a time per runner (the CPU backend uses all its threads; a GPU
  // runner the whole device).
  virtual void RunBatch(const std::vector<v1::SimulationSpec>& specs,
                        const std::vector<RunControl>& controls,
                        const MemberOutcomeSink& on_outcome) = 0;

  // The same, collecting the outcomes to the end of the batch: entry k is member k's.
  std::vector<absl::StatusOr<v1::SimulationResult>> RunBatch(
      const std::vector<v1::SimulationSpec>& specs, const std::vector<RunControl>& controls) {
    std::vector<absl::StatusOr<v1::SimulationResult>> out(specs.size(),
                                                          absl::UnknownError("not handed over"));
    RunBatch(specs, controls, [&out](std::size_t k, absl::StatusOr<v1::SimulationResult> r) {
      if (k < out.size()) out[k] = std::move(r);
    });
    return out;
  }
};

// The CPU backend (RunSimulationBatch over CreateCpuBatch, OpenMP). threads = 0 -> all OpenMP
// threads. The results do not depend on the thread count (run.h contract) nor on the batch.
std::unique_ptr<JobRunner> MakeCpuJobRunner(int threads);

// The CUDA backend on GPU `device` (only in a build with CUDA; cuda_job_runner.cc): advertises
// BACKEND_CUDA, the device's name and memory; a batch is one CreateCudaBatchBackend on it.
// UNAVAILABLE without a driver or GPU, INVALID_ARGUMENT for a device that does not exist.
absl::StatusOr<std::unique_ptr<JobRunner>> MakeCudaJobRunner(int device);

}  // namespace bpmcal::worker
