// The bpmcal CLI's commands over CalibrationService. See CliUsage() for the commands and
// exit codes.
#pragma once

#include <ostream>

#include "client/cli_args.h"

namespace bpmcal::client {

// Runs the parsed command; writes results to `out` and diagnostics/progress to `err`.
// Returns the exit code (client/exit_codes.h). Blocking; single-threaded; never throws.
int RunCommand(const CliArgs& args, std::ostream& out, std::ostream& err, bool err_is_tty);

}  // namespace bpmcal::client
