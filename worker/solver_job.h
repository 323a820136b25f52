// One job on the solver, whatever the backend: RunSimulation (run.h) with the worker's progress,
// cancel and job-file (VTK series) plumbing. The CPU and the CUDA JobRunners both call it, so
// a job reports and uploads the same way on either.
#pragma once

#include "absl/status/statusor.h"
#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scenario.pb.h"
#include "solver/scenario/run.h"
#include "worker/job_runner.h"

namespace bpmcal::worker {

// Runs `spec` with `options` (threads and backend chosen by the caller; its on_progress,
// cancelled and on_snapshot are set here from `control`). Snapshots of a spec with
// outputs.vtk_interval_s go to control.on_file as a VTK series within control.file_budget_bytes
// (vtk_series.h). Errors as RunSimulation's; an exception from the solver (e.g. std::bad_alloc)
// becomes INTERNAL, never escapes. Runs on the calling thread; `control` must outlive the call.
// A spec with bed_prepare is a bed preparation instead: PrepareBed (solver/scenario/bed.h) with
// `options` (the worker's backend and threads; no snapshots), its bed file handed to
// control.on_file as kBedJobFileName (bed_file.h; kind "packed-bed", whatever file_budget_bytes
// says: it is the job's product), and a result with bed_sha256 (SHA-256 of those bytes), bed (the
// facts) and facts (the settling run's, with the preparation's wall time).
absl::StatusOr<v1::SimulationResult> RunSolverJob(const v1::SimulationSpec& spec,
                                                  const RunControl& control, RunOptions options);

}  // namespace bpmcal::worker
