// Commands that follow and fetch jobs: `watch [ID]`, `fetch ID --out DIR [--vtk]`, and the
// waiting loop `simulate` shares with `watch ID`. See CliUsage() and docs/service.md.
#pragma once

#include <chrono>
#include <string>

#include "absl/status/statusor.h"
#include "client/cli_context.h"

namespace bpmcal::client {

// Polls GetJob every `poll` until the job is terminal, showing progress on cli.err: a bar
// redrawn in place on a terminal, else a line per state change or per 10 % of progress.
// Rides out an unreachable coordinator for up to 60 s (it may be restarting). Returns the
// final job, or the RPC error (NOT_FOUND, UNAVAILABLE after the 60 s, ...). Blocking.
absl::StatusOr<v1::Job> WaitForJob(const CliContext& cli, const std::string& id,
                                   std::chrono::milliseconds poll);

// `bpmcal watch ID`: WaitForJob, exit code by the final state (0 / 4 / 5). With no ID: every
// QUEUED or RUNNING job as a table (redrawn on a terminal; a line per change otherwise),
// each finishing job's final state, until none is left (exit 0) or Ctrl-C.
int WatchCommand(const CliContext& cli);

// `bpmcal fetch ID --out DIR [--overwrite] [--vtk]`: writes the finished job's result folder
// (curve.csv, bond_stats.csv, summary.json, spec.json; states.csv + walls.csv for dynamic
// runs) like `bpmcal simulate`. Exit 10 when the job has not finished, 4 / 5 when it FAILED /
// was CANCELLED (nothing to fetch), 9 when DIR cannot be written. --vtk adds DIR/vtk/: the
// job's snapshots as its worker uploaded them (client/job_files.h), in the same staged folder;
// exit 8 (and nothing written) when the job has none or only part of them.
int FetchCommand(const CliContext& cli);

}  // namespace bpmcal::client
