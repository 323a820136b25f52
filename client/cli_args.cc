#include "client/cli_args.h"

#include <unistd.h>

#include <set>

#include "absl/strings/str_cat.h"
#include "common/net/default_address.h"

namespace bpmcal::client {

std::string CliUsage() {
  return R"(bpmcal: submit and inspect simulations on a bpmcal-coordinator.

Usage: bpmcal [--server ADDR] [--token T] [--tls-ca FILE] COMMAND ...
  simulate SPEC.json [--scenario SCENARIO.json] --out DIR [--name N] [--json] [--overwrite]
  simulate SPEC.json [--scenario SCENARIO.json] --no-wait [--name N] [--json]
  simulate SPEC.json --bed BED.bpmbed (--out DIR | --no-wait) [...]
      A compaction of a prepared bed (bpmcal-sim bed prepare): the bed file is uploaded to the
      coordinator's artifact store (once; by its SHA-256) and the job names it; SPEC.json's
      scene holds only materials and laws. Workers fetch the bed by hash and cache it.
      Submit a one-off simulation. SPEC.json is a SimulationSpec (scene + scenario), or a
      scene when --scenario is given. The job's name is --name, else the file's stem (its
      folder's name for a file called spec.json). Waits (progress bar on a
      terminal, plain lines otherwise), then writes curve.csv, bond_stats.csv, summary.json
      and spec.json into DIR (which must not be a non-empty folder, unless --overwrite).
      --no-wait prints the job id and returns at once (no --out: fetch the result later).
      Ctrl-C stops waiting only; the job goes on (bpmcal cancel ID stops it).
  watch [ID] [--poll-ms N]
      Follow a job until it ends (exit code as simulate's), or with no ID every queued and
      running job until none is left. Ctrl-C stops watching only; re-attach any time.
  fetch ID --out DIR [--overwrite] [--vtk]
      Write a finished job's result folder (the files simulate writes); --vtk adds DIR/vtk/,
      the job's snapshots (specs with scenario.outputs.vtk_interval_s; exit 8 if none).
  jobs [--state queued|running|succeeded|failed|cancelled] [--limit N] [--json]
  job ID [--json]          state, progress; for a finished job its stop reason, steps, wall
                           time and peak piston force
  workers [--json]
  cancel ID [--json]
  experiment import FILES... --id ID --out FILE [...]
      Import instrument CSVs as an experiment file (local; bpmcal experiment --help).
  campaign submit FILE [--wait]     create a calibration campaign (docs/campaigns.md)
  campaign list | show ID | best ID | trials ID [--json|--csv]
  campaign watch ID                 live table of trials, best so far, ETA (re-attachable)
  campaign pause|resume|cancel ID
  campaign export ID --out DIR      trials.csv, experiment_<id>.csv, best_<id>.csv
  campaign plot ID --out DIR        export, then tools/bpmcal-plot campaign DIR (or $BPMCAL_PLOT)

Global flags:
  --server ADDR   coordinator unix:PATH or host[:port] (env BPMCAL_SERVER; default the
                  per-user socket unix:$XDG_RUNTIME_DIR/bpmcal.sock, or
                  unix:/tmp/bpmcal-$UID/bpmcal.sock without XDG_RUNTIME_DIR; "host" means
                  port 7400, ":7400" and "7400" mean 127.0.0.1)
  --token T       client-role token (env BPMCAL_CLIENT_TOKEN; BPMCAL_TOKEN is deprecated)
  --tls-ca FILE   PEM CA bundle: connect with TLS
  --json          JSON instead of a table: numbers as numbers, states as --state takes them
  --version, --help

Exit codes:
  0 ok                      6 coordinator unreachable
  1 internal error          7 token missing or refused
  2 usage error             8 no such job
  3 bad input (spec file,   9 output folder could not be written
    or refused as invalid)  10 the job has not finished (fetch)
  4 the job failed
  5 the job was cancelled
)";
}

absl::StatusOr<CliArgs> ParseCliArgs(const std::vector<std::string>& args,
                                     const std::function<const char*(const char*)>& getenv) {
  static const std::set<std::string> kValueFlags = {
      "--server",   "--token", "--tls-ca", "--state",   "--limit",
      "--scenario", "--out",   "--name",   "--poll-ms", "--bed"};
  static const std::set<std::string> kBoolFlags = {"--json", "--no-wait", "--overwrite", "--vtk",
                                                   "--version"};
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
    } else if (a == "--wait" || a == "--csv") {
      out.values[a] = "1";
    } else if (a == "--vtk") {
      out.vtk = true;
    } else if (a == "--version") {
      out.version = true;
    } else if (a.rfind("--", 0) == 0) {
      std::string value;
      const size_t eq = a.find('=');
      if (eq != std::string::npos) {
        value = a.substr(eq + 1);
        a = a.substr(0, eq);
      } else if (kValueFlags.count(a) > 0) {
        if (i + 1 >= args.size())
          return absl::InvalidArgumentError(absl::StrCat(a, ": needs a value"));
        value = args[++i];
      }
      if (kBoolFlags.count(a) > 0) {
        return absl::InvalidArgumentError(absl::StrCat(a, ": takes no value"));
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
  if (out.command.empty() && !out.help && !out.version) {
    return absl::InvalidArgumentError("missing COMMAND (see bpmcal --help)");
  }
  auto env = [&getenv](const char* name, const char* fallback) {
    const char* v = getenv(name);
    return std::string((v != nullptr && v[0] != '\0') ? v : fallback);
  };
  out.server = out.Value(
      "--server",
      env("BPMCAL_SERVER", net::DefaultLocalAddress(getenv("XDG_RUNTIME_DIR"), getuid()).c_str()));
  // One variable per secret: the client role's token is BPMCAL_CLIENT_TOKEN everywhere (the
  // coordinator reads the same name); BPMCAL_TOKEN, the CLI's old name, still works.
  std::string token = env("BPMCAL_CLIENT_TOKEN", "");
  if (token.empty() && !env("BPMCAL_TOKEN", "").empty()) {
    token = env("BPMCAL_TOKEN", "");
    out.warnings.push_back("BPMCAL_TOKEN is deprecated: set BPMCAL_CLIENT_TOKEN instead");
  }
  out.token = out.Value("--token", token);
  out.tls_ca = out.Value("--tls-ca");
  return out;
}

}  // namespace bpmcal::client
