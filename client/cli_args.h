// Command-line parsing of the bpmcal CLI: `bpmcal [global flags] COMMAND [args] [flags]`.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace bpmcal::client {

struct CliArgs {
  std::string command;                  // simulate, watch, fetch, jobs, job, workers, cancel, help
  std::vector<std::string> positional;  // after the command
  std::map<std::string, std::string> values;  // "--flag" -> value (flags with values)
  bool json = false;                          // --json
  bool no_wait = false;                       // --no-wait
  bool overwrite = false;                     // --overwrite (simulate: replace a non-empty --out)
  bool vtk = false;                           // --vtk (fetch)
  bool help = false;                          // --help / -h / `help`
  bool version = false;                       // --version
  std::vector<std::string> warnings;          // e.g. a deprecated environment variable used
  // Resolved globals: flag, else environment, else default.
  std::string server;  // --server / BPMCAL_SERVER / net::DefaultLocalAddress()
  std::string token;   // --token / BPMCAL_CLIENT_TOKEN (/ BPMCAL_TOKEN, deprecated)
  std::string tls_ca;  // --tls-ca
  std::string Value(const std::string& flag, const std::string& fallback = "") const {
    auto it = values.find(flag);
    return it == values.end() ? fallback : it->second;
  }
};

// The --help text, with the exit codes.
std::string CliUsage();

// Flags may come before or after the command; "--flag=value" and "--flag value" both work.
// INVALID_ARGUMENT naming the flag for an unknown flag, a missing value or a value given to a
// flag that takes none; a missing command is INVALID_ARGUMENT too (unless --help/--version).
// Stray positional arguments are the commands' to refuse (each knows how many it takes).
absl::StatusOr<CliArgs> ParseCliArgs(const std::vector<std::string>& args,
                                     const std::function<const char*(const char*)>& getenv);

}  // namespace bpmcal::client
