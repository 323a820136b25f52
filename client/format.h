// Human-readable and JSON renderings of jobs and workers for the bpmcal CLI. Pure functions.
#pragma once

#include <string>
#include <vector>

#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/service.pb.h"
#include "client/json_out.h"

namespace bpmcal::client {

// "QUEUED", "RUNNING" (a live lease: JOB_STATE_LEASED), "SUCCEEDED", ... .
std::string StateName(v1::JobState state);

// Parses "queued" / "QUEUED" / "JOB_STATE_QUEUED" (case-insensitive); "running" and "leased"
// are JOB_STATE_LEASED. false when unknown.
bool ParseState(const std::string& text, v1::JobState* state);

// One progress line: a bar of `bar_width` cells filled by progress.fraction (clamped to
// [0, 1]), the percentage, the state, model time and steps/s, e.g.
// "[#####-----]  50.0% RUNNING t=1.000e-03 s 2.0e+04 steps/s" (the bar is ProgressBar of
// common/base/progress_bar.h, the style bpmcal-sim shows too).
std::string ProgressLine(const v1::Job& job, int bar_width);

// Tables with a header line; columns separated by two spaces, each as wide as its longest
// value. A worker's STATUS is alive, stopped (it exited cleanly) or lost (went silent).
std::string JobsTable(const v1::ListJobsResponse& jobs);
std::string WorkersTable(const v1::ListWorkersResponse& workers);
// "key: value" lines of one job.
std::string JobDetail(const v1::Job& job);
// `bpmcal watch`: one line per job (id, name, progress line, worker), and a block of them.
std::string WatchLine(const v1::Job& job);
std::string WatchTable(const std::vector<v1::Job>& jobs);

// Largest piston force of the curve in N (0 for a run without a curve).
double PeakPistonForce(const v1::SimulationResult& result);
// "stop force after 143116 steps, 0.0286 s model time, 2.7 s wall time, peak piston force
// 20.01 N" (no peak for a run without a curve).
std::string ResultSummaryLine(const v1::SimulationResult& result);
// "key: value" lines of a result's facts: stop reason, steps, wall time, peak force, sizes.
std::string ResultDetail(const v1::SimulationResult& result);

}  // namespace bpmcal::client
