// The worker's view of a solver backend: run one SimulationSpec, report progress, stop when
// asked. The CPU runner wraps bpmcal::RunSimulation; a CUDA runner (--backend cuda --device N)
// plugs in behind the same interface; unit tests use a fake.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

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

// Callbacks a runner invokes while a job runs. They are called on the thread that called
// JobRunner::Run, never concurrently with each other; any may be empty.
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

class JobRunner {
 public:
  virtual ~JobRunner() = default;

  // What this runner offers the coordinator (backend, device, memory, threads, version).
  // Thread-safe; cheap.
  virtual v1::Capabilities Capabilities() const = 0;

  // Runs one simulation to its end. Returns the result, or the solver's status:
  // INVALID_ARGUMENT / FAILED_PRECONDITION (bad spec), ABORTED (divergence), CANCELLED
  // (control.cancelled() returned true), anything else = an internal/resource failure.
  // Must not throw. One call at a time per runner (the CPU backend uses all its threads).
  virtual absl::StatusOr<v1::SimulationResult> Run(const v1::SimulationSpec& spec,
                                                   const RunControl& control) = 0;
};

// The CPU backend (bpmcal::RunSimulation with OpenMP). threads = 0 -> all OpenMP threads.
// The result does not depend on the thread count (run.h contract).
std::unique_ptr<JobRunner> MakeCpuJobRunner(int threads);

// The CUDA backend on GPU `device` (only in a build with CUDA; cuda_job_runner.cc): advertises
// BACKEND_CUDA, the device's name and memory. UNAVAILABLE without a driver or GPU,
// INVALID_ARGUMENT for a device that does not exist. One job at a time.
absl::StatusOr<std::unique_ptr<JobRunner>> MakeCudaJobRunner(int device);

}  // namespace bpmcal::worker
