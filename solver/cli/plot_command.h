// `bpmcal-sim plot`: runs the plotting tool tools/bpmcal-plot (python3 + matplotlib) on an
// output folder. The tool is looked up, in order: $BPMCAL_PLOT; bpmcal-plot beside this binary
// (an installed bin/); ../share/bpmcal/bpmcal-plot from it; the source tree it was built from.
#pragma once

#include <string>

namespace bpmcal {

// The path of the plotting tool, or "" when none is found.
std::string FindPlotTool();

// Runs `bpmcal-plot run RUN_DIR [--out PLOT_DIR]` (plot_dir may be empty) and waits.
// Returns the tool's exit status (0 written, 2 usage, 3 bad input files, 1 matplotlib missing),
// or -1 when the tool cannot be found or started, with the reason (and the fix) in *error.
// Blocking; not thread-safe (forks).
int RunPlotTool(const std::string& run_dir, const std::string& plot_dir, std::string* error);

}  // namespace bpmcal
