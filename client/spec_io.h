// The CLI's file side: reading spec files and writing a result folder, through solver/io
// (the same code bpmcal-sim uses, so `bpmcal simulate` and `bpmcal-sim run` write the same
// files).
#pragma once

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scenario.pb.h"

namespace bpmcal::client {

// spec_path: a SimulationSpec JSON file, or a Scene JSON file when scenario_path is not empty.
// Returns INVALID_ARGUMENT / NOT_FOUND with one message naming the file, field and reason.
absl::StatusOr<v1::SimulationSpec> LoadSpec(const std::string& spec_path,
                                            const std::string& scenario_path);

// Writes curve.csv, bond_stats.csv and summary.json into `dir` (created; nothing half-written
// is left on error).
absl::Status WriteResultFolder(const v1::SimulationResult& result, const std::string& dir);

}  // namespace bpmcal::client
