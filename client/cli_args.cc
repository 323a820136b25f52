#include "client/cli_args.h"

#include <unistd.h>

#include <set>

#include "absl/strings/str_cat.h"
#include "proto/default_address.h"

namespace bpmcal::client {

std::string CliUsage() {
  return R"(bpmcal: submit and inspect simulations on a bpmcal-coordinator.

Usage: bpmcal [--server ADDR] [--token T] [--tls-ca FILE] COMMAND ...
  simulate SPEC.json [--scenario SCENARIO.json] --out DIR [--name N] [--no-wait] [--json]
           [--overwrite]
      Submit a one-off simulation. SPEC.json is a SimulationSpec (scene + scenario), or a
      scene when --scenario is given. Waits (progress bar on a terminal, plain lines
      otherwise), then writes curve.csv, bond_stats.csv and summary.json into DIR (which
      must not be a non-empty folder, unless --overwrite).
      --no-wait prints the job id and returns at once. Ctrl-C stops waiting only; the job
      goes on (bpmcal cancel ID stops it).
  jobs [--state queued|leased|succeeded|failed|cancelled] [--limit N] [--json]
  job ID [--json]
  workers [--json]
  cancel ID [--json]

Global flags:
  --server ADDR   coordinator host:port or unix:PATH (env BPMCAL_SERVER; default the
                  per-user socket unix:$XDG_RUNTIME_DIR/bpmcal.sock, or
                  unix:/tmp/bpmcal-$UID/bpmcal.sock without XDG_RUNTIME_DIR)
  --token T       client-role token (env BPMCAL_TOKEN)
  --tls-ca FILE   PEM CA bundle: connect with TLS
  --json          print protobuf JSON instead of a table (read commands)

Exit codes:
  0 ok                      5 the job was cancelled
  1 internal error          6 coordinator unreachable
  2 usage error             7 token missing or refused
  3 bad input (spec file,   8 no such job
    or refused as invalid)  9 output folder could not be written
  4 the job failed
)";
}

absl::StatusOr<CliArgs> ParseCliArgs(const std::vector<std::string>& args,
                                     const std::function<const char*(const char*)>& getenv) {
  static const std::set<std::string> kValueFlags = {"--server", "--token", "--tls-ca",
                                                    "--state",  "--limit", "--scenario",
                                                    "--out",    "--name",  "--poll-ms"};
  CliArgs out;
  for (size_t i = 0; i < args.size(); ++i) {
    std::string a = args[i];
    if (a == "--help" || a == "-h") {
      out.help = true;
    } else if (a == "--json") {
      out.json = true;
    } else if (a == "--no-wait") {
      out.no_wait = true;
    } else if (a == "--overwrite") {
      out.overwrite = true;
    } else if (a.rfind("--", 0) == 0) {
      std::string value;
      const size_t eq = a.find('=');
      if (eq != std::string::npos) {
        value = a.substr(eq + 1);
        a = a.substr(0, eq);
      } else if (kValueFlags.count(a) > 0) {
        if (i + 1 >= args.size()) return absl::InvalidArgumentError(absl::StrCat(a, ": needs a value"));
        value = args[++i];
      }
      if (kValueFlags.count(a) == 0) {
        return absl::InvalidArgumentError(absl::StrCat(a, ": unknown flag (see bpmcal --help)"));
      }
      out.values[a] = value;
    } else if (out.command.empty()) {
      out.command = a;
    } else {
      out.positional.push_back(a);
    }
  }
  if (out.command == "help") out.help = true;
  if (out.command.empty() && !out.help) {
    return absl::InvalidArgumentError("missing COMMAND (see bpmcal --help)");
  }
  auto env = [&getenv](const char* name, const char* fallback) {
    const char* v = getenv(name);
    return std::string((v != nullptr && v[0] != '\0') ? v : fallback);
  };
  out.server = out.Value(
      "--server",
      env("BPMCAL_SERVER", DefaultLocalAddress(getenv("XDG_RUNTIME_DIR"), getuid()).c_str()));
  out.token = out.Value("--token", env("BPMCAL_TOKEN", ""));
  out.tls_ca = out.Value("--tls-ca");
  return out;
}

}  // namespace bpmcal::client
