// `bpmcal-sim bed prepare` and the input side of `bpmcal-sim bed compact` (packed beds,
// docs/scene-format.md "Packed beds").
#pragma once

#include <cstdio>
#include <functional>
#include <string>

#include "absl/status/statusor.h"
#include "bpmcal/v1/scenario.pb.h"
#include "solver/scenario/run.h"

namespace bpmcal {

// Prepares the bed of the BedSpec JSON at `bed_json` and writes, into `out_dir` (staged: the
// folder appears only when complete), bed.bpmbed (the bed file, common/formats/bed_file.h),
// bed.json (the BedFacts, the file's SHA-256, the spec hash and the wall times) and
// bed-spec.json (the input). Prints a summary to stdout. Returns 0, or sets *error and returns
// the bpmcal-sim exit code: 3 bad input, 4 preparation failed, 5 cancelled, 6 output error.
int PrepareBedCommand(const std::string& bed_json, const std::string& out_dir, bool overwrite,
                      const RunOptions& options, std::string* error);

// The spec of `bpmcal-sim bed compact SPEC.json --bed FILE`: LoadBedCompactionFiles'
// merged spec (common/formats/bed_file.h).
absl::StatusOr<v1::SimulationSpec> LoadBedCompaction(const std::string& spec_json,
                                                     const std::string& bed_file);

}  // namespace bpmcal
