// bpmcal: the command-line client of bpmcal-coordinator (bpmcal --help).
#include <unistd.h>

#include <cstdlib>
#include <iostream>

#include "client/cli_args.h"
#include "client/commands.h"
#include "client/exit_codes.h"
#include "client/experiment_commands.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  // Local commands with their own flags (no coordinator involved).
  if (!args.empty() && args[0] == "experiment") {
    return bpmcal::client::RunExperimentCommand({args.begin() + 1, args.end()}, std::cout,
                                                std::cerr);
  }
  auto parsed = bpmcal::client::ParseCliArgs(args, [](const char* n) { return std::getenv(n); });
  if (!parsed.ok()) {
    std::cerr << "bpmcal: " << parsed.status().message() << "\n";
    return bpmcal::client::kExitUsage;
  }
  return bpmcal::client::RunCommand(*parsed, std::cout, std::cerr, isatty(STDERR_FILENO) == 1);
}
