// The jobs of one batch on the solver, whatever the backend: RunSimulationBatch (batch.h) with
// each job's own progress, cancel and job-file (VTK series) plumbing. The CPU and the CUDA
// JobRunners both call it, so a job reports and uploads the same way on either, alone or in a
// batch (a lone job is a batch of one).
#pragma once

#include <vector>

#include "absl/status/statusor.h"
#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scenario.pb.h"
#include "solver/scenario/batch.h"
#include "solver/scenario/run.h"
#include "worker/job_runner.h"

namespace bpmcal::worker {

// Runs specs[k] under controls[k] (sizes must match, else every member's outcome is
// INVALID_ARGUMENT) as one RunSimulationBatch with `options` (threads, and the backend of the
// members that run alone; its callbacks are ignored: each member's come from its control) and
// `make_batch` (null: the CPU batch), handing member k's outcome to on_outcome(k, ...) as soon
// as member k has ended (batch.h's MemberResultSink: once per member, on the calling thread,
// between two block advances; it must not throw). Snapshots of a member whose spec sets
// outputs.vtk_interval_s go to its control.on_file as a VTK series within its
// control.file_budget_bytes (vtk_series.h), handed over only when that member succeeded and
// before its outcome. An outcome is member k's result or RunSimulation's error; an exception
// from the solver (e.g. std::bad_alloc) becomes INTERNAL for every member not yet handed over,
// never escapes. Runs on the calling thread; `controls` must outlive the call.
// A spec with bed_prepare is a bed preparation instead, run alone before the batch: PrepareBed
// (solver/scenario/bed.h) with `options` (the worker's backend and threads; no snapshots), its
// bed file handed to control.on_file as kBedJobFileName (bed_file.h; kind "packed-bed", whatever
// file_budget_bytes says: it is the job's product), and a result with bed_sha256 (SHA-256 of
// those bytes), bed (the facts) and facts (the settling run's, with the preparation's wall time).
void RunSolverJobs(const std::vector<v1::SimulationSpec>& specs,
                   const std::vector<RunControl>& controls, const RunOptions& options,
                   const BatchFactory& make_batch, const MemberResultSink& on_outcome);

}  // namespace bpmcal::worker
