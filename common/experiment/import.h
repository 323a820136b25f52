// Experiment import (physics.md §4; docs/experiments.md): instrument CSVs of time, distance and
// force become SI repetitions, each cut at its detected start, and their mean ± std on a common
// grid, the curve a campaign's objective compares simulations with.
#pragma once

#include <filesystem>

#include "absl/status/statusor.h"
#include "bpmcal/v1/experiment.pb.h"

namespace bpmcal {

// Reads experiment.source's CSV files (relative paths against base_dir), converts to SI, detects
// the start, averages repetitions onto a common grid; returns a copy of `experiment` with
// repetitions, curve and content_hash filled. INVALID_ARGUMENT naming file, line and reason.
//
// Details: each record is cut at DetectStart(force, start_window, start_rise_points) and its
// displacement counted from there (time keeps the instrument's clock). The curve's x is
// displacement [m] (single bead) or strain = displacement / initial_height_m (bed); mean/std
// are force [N] or stress = F / (pi die_diameter_m^2 / 4) [Pa], over source.grid_points points
// (default 200) on the range all repetitions cover (experiment/grid.h). Experiment fields are
// checked first (id [A-Za-z0-9_.-]+, at least one file, positive bed height and die diameter,
// finite weight >= 0), refused as INVALID_ARGUMENT naming the field. Reads files only;
// thread-safe; the same files and options give the same bits and hash.
absl::StatusOr<v1::Experiment> ImportExperiment(const v1::Experiment& experiment,
                                                const std::filesystem::path& base_dir);

}  // namespace bpmcal
