// The CLI's file side: reading spec files and writing a result folder, through common/formats
// (the same code bpmcal-sim uses, so `bpmcal simulate` and `bpmcal-sim run` write the same
// files).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scenario.pb.h"

namespace bpmcal::client {

// spec_path: a SimulationSpec JSON file, or a Scene JSON file when scenario_path is not empty.
// Returns INVALID_ARGUMENT / NOT_FOUND with one message naming the file, field and reason.
absl::StatusOr<v1::SimulationSpec> LoadSpec(const std::string& spec_path,
                                            const std::string& scenario_path);

// OK if `dir` may be written: it does not exist or is an empty folder, or `overwrite`.
// FAILED_PRECONDITION otherwise (checked before submitting, so no simulation is wasted).
absl::Status CheckOutputFolder(const std::string& dir, bool overwrite);

// Writes curve.csv, bond_stats.csv, summary.json, spec.json when `spec` is not null (the
// input, as `bpmcal-sim run` records it), and states.csv + walls.csv for a dynamic run with
// recorded states, into `dir`, built in a hidden sibling and renamed into place
// (common/formats/staged_dir.h): on error nothing half-written is left and `dir` is unchanged.
// An existing non-empty `dir` is replaced only with `overwrite`. `extra` (may be null): more
// files (relative path with at most one folder, e.g. "vtk/particles.pvd"; bytes) written into
// the same staged folder, so the whole result appears at once.
absl::Status WriteResultFolder(
    const v1::SimulationResult& result, const v1::SimulationSpec* spec, const std::string& dir,
    bool overwrite, const std::vector<std::pair<std::string, std::string>>* extra = nullptr);

// The job name `simulate` submits without --name: the file's stem, or its folder's name when
// the stem is "spec" (examples/coarse-aerogel/spec.json -> "coarse-aerogel"), so that jobs
// are not all called "spec". (scenario.name is a description, often a sentence: too long for
// a name column.) Pure.
std::string DefaultJobName(const std::string& spec_path);

}  // namespace bpmcal::client
