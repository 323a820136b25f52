// bpmcal: the command-line client of bpmcal-coordinator (bpmcal --help).
#include <unistd.h>

#include <cstdlib>
#include <iostream>

#include "client/cli_args.h"
#include "client/commands.h"
#include "client/exit_codes.h"
#include "client/experiment_commands.h"
#include "common/base/version.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  // Local commands with their own flags (no coordinator involved).
  if (!args.empty() && args[0] == "experiment") {
    return bpmcal::client::RunExperimentCommand({args.begin() + 1, args.end()}, std::cout,
                                                std::cerr);
  }
  auto parsed = bpmcal::client::ParseCliArgs(args, [](const char* n) { return std::getenv(n); });
  if (!parsed.ok()) {
    std::cerr << "bpmcal: " << parsed.status().message() << " (see bpmcal --help)\n";
    return bpmcal::client::kExitUsage;
  }
  if (parsed->version && !parsed->help) {
    std::cout << "bpmcal " << bpmcal::CodeVersion() << "\n";
    return bpmcal::client::kExitOk;
  }
  for (const std::string& w : parsed->warnings) std::cerr << "bpmcal: warning: " << w << "\n";
  return bpmcal::client::RunCommand(*parsed, std::cout, std::cerr, isatty(STDERR_FILENO) == 1);
}
