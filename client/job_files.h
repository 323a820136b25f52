// A finished job's files from the coordinator (job artifacts, docs/service.md "Snapshots of a
// job"): the VTK series a worker uploaded for a spec with scenario.outputs.vtk_interval_s.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "client/cli_context.h"

namespace bpmcal::client {

struct VtkSeriesFiles {
  // (path relative to the result folder, e.g. "vtk/particles.pvd"; bytes), by name.
  std::vector<std::pair<std::string, std::string>> files;
  int snapshots = 0;          // DataSets in particles.pvd
  double first_time_s = 0.0;  // model time of the first and last snapshot [s]
  double last_time_s = 0.0;
};

// Lists the SUCCEEDED job's files (ListJobArtifacts), checks that the series is whole (the
// three .pvd collections and every .vtp they name) and downloads it (FetchArtifact, sizes
// checked). NOT_FOUND with the reason and what to do when the job has no snapshots (its spec
// asked for none, or its worker uploaded none) or only part of them; RPC errors as they come.
absl::StatusOr<VtkSeriesFiles> FetchJobVtk(const CliContext& cli, const std::string& job_id);

}  // namespace bpmcal::client
