// `bpmcal experiment ...`: local commands on experiment files (no coordinator needed).
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace bpmcal::client {

// Usage text of `bpmcal experiment`.
std::string ExperimentUsage();

// Runs `bpmcal experiment SUBCOMMAND ...`; `args` are the words after "experiment".
// `import FILES... --id ID --out FILE [options]` (ExperimentUsage()) reads the CSVs, writes the
// Experiment as protobuf JSON to FILE and a one-line summary to `out`; errors go to `err`.
// Returns the exit code (client/exit_codes.h): 2 usage, 3 refused input (file, line and
// reason printed), 9 output not written. Blocking; never throws.
int RunExperimentCommand(const std::vector<std::string>& args, std::ostream& out,
                         std::ostream& err);

}  // namespace bpmcal::client
