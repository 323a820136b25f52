#include "server/flags.h"

#include <arpa/inet.h>
#include <netinet/in.h>

#include <algorithm>
#include <cstdlib>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "common/net/default_address.h"

namespace bpmcal::server {

const char kCoordinatorUsage[] = R"(usage: bpmcal-coordinator --db PATH [options]

Owns the bpmcal SQLite database and job queue; serves CalibrationService (clients) and
WorkerService (workers) over gRPC, with grpc.health.v1 health checking and reflection.

  --db PATH              SQLite database (created 0600 and migrated if needed; env
                         BPMCAL_DB)                                              [required]
  --listen ADDR          unix:PATH or host:port to listen on (env BPMCAL_LISTEN; port 0
                         picks one). Default: the per-user socket
                         unix:$XDG_RUNTIME_DIR/bpmcal.sock, or unix:/tmp/bpmcal-$UID/bpmcal.sock
                         (created 0600 in a 0700 directory: only this user can connect).
                         A loopback port is open to every local user: give it tokens on a
                         shared host.
  --port-file PATH       write the bound port and a newline there once serving
  --lease-seconds N      lease period, fractional allowed (default 30)
  --heartbeat-ms N       heartbeat interval suggested to workers (default lease/4)
  --max-attempts N       default attempts per job before it fails for good (default 3)
  --max-wait-ms N        cap of AcquireJob's long poll (default 30000)
  --client-token T       token of the client role  (or env BPMCAL_CLIENT_TOKEN)
  --worker-token T       token of the worker role  (or env BPMCAL_WORKER_TOKEN)
                         Both are required when --listen is a non-loopback port.
                         Calls send "authorization: Bearer <token>".
  --tls-cert FILE        PEM certificate chain (with --tls-key: serve TLS)
  --tls-key FILE         PEM private key
  --require-tokens       refuse to start without both tokens, whatever --listen is (a
                         coordinator for every user of a host: the systemd unit sets it)
  --metrics-listen ADDR  serve Prometheus metrics at http://ADDR/metrics (default off;
                         e.g. 127.0.0.1:9740; plain HTTP, no token: keep it off the internet)
  --http-listen ADDR     serve the web dashboard at http://ADDR/ (default off; e.g.
                         127.0.0.1:7480). Off loopback it needs --client-token.
  --http-view-token T    dashboard token that may only read (env BPMCAL_HTTP_VIEW_TOKEN);
                         the client token may also pause, resume and cancel
  --db-check C           start-up check of --db: quick (PRAGMA quick_check, default), full
                         (PRAGMA integrity_check: reads every page) or none (writability
                         only); a read-only file or a failed check is refused (exit 3)
  --log-level L          debug | info | warn | error (default info)
  --version              print the version and exit
  --help                 this text

Maintenance (may run while the coordinator serves; docs/service.md "Backups and retention"):
  bpmcal-coordinator backup --db PATH --out FILE
  bpmcal-coordinator prune --db PATH --retain-days N [--dry-run]

Exit status: 0 after a clean shutdown (SIGTERM/SIGINT), 1 on another start-up error (port
in use, unreadable certificate), 2 usage error (bad flags, --listen off loopback without
tokens), 3 when the database cannot be opened, written, checked or migrated (a read-only or
immutable file, a damaged page, a schema newer than this binary). 2 and 3 are configuration
errors: restarting does not help.
)";

bool IsLoopbackAddress(const std::string& listen) {
  std::string host = listen;
  if (absl::StartsWith(host, "[")) {
    const size_t close = host.find(']');
    host = host.substr(1, close == std::string::npos ? std::string::npos : close - 1);
  } else if (size_t colon = host.rfind(':'); colon != std::string::npos) {
    host = host.substr(0, colon);
  }
  if (host == "localhost") return true;
  // A literal address, never a name that merely starts like one ("127.0.0.1.example.com").
  in_addr v4;
  if (inet_pton(AF_INET, host.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6;
  return inet_pton(AF_INET6, host.c_str(), &v6) == 1 && IN6_IS_ADDR_LOOPBACK(&v6);
}

absl::StatusOr<CoordinatorFlags> ParseCoordinatorFlags(int argc, char** argv) {
  CoordinatorFlags f;
  // Environment first, flags override (as for the tokens): units and containers configure
  // the coordinator through BPMCAL_DB / BPMCAL_LISTEN.
  if (const char* e = std::getenv("BPMCAL_DB"); e != nullptr && e[0] != '\0') f.db = e;
  if (const char* e = std::getenv("BPMCAL_LISTEN"); e != nullptr && e[0] != '\0') f.listen = e;
  bool client_token_set = false, worker_token_set = false, http_view_token_set = false;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      f.help = true;
      return f;
    }
    if (arg == "--version") {
      f.version = true;
      return f;
    }
    if (!absl::StartsWith(arg, "--")) {
      return absl::InvalidArgumentError(absl::StrCat("unexpected argument '", arg, "'"));
    }
    std::string name = arg, value;
    bool has_value = false;
    if (size_t eq = arg.find('='); eq != std::string::npos) {
      name = arg.substr(0, eq);
      value = arg.substr(eq + 1);
      has_value = true;
    }
    auto next = [&]() -> absl::StatusOr<std::string> {
      if (has_value) return value;
      if (i + 1 >= argc) return absl::InvalidArgumentError(absl::StrCat(name, ": needs a value"));
      return std::string(argv[++i]);
    };
    if (name == "--require-tokens") {  // the one flag without a value
      if (has_value) return absl::InvalidArgumentError("--require-tokens: takes no value");
      f.require_tokens = true;
      continue;
    }
    absl::StatusOr<std::string> v = next();
    if (!v.ok()) return v.status();
    auto bad = [&](const char* why) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": ", why, ", got '", *v, "'"));
    };
    if (name == "--db") {
      f.db = *v;
    } else if (name == "--listen") {
      f.listen = *v;
    } else if (name == "--port-file") {
      f.port_file = *v;
    } else if (name == "--lease-seconds") {
      if (!absl::SimpleAtod(*v, &f.lease_seconds) || !(f.lease_seconds >= 0.05) ||
          f.lease_seconds > 86400) {
        return bad("must be a number of seconds in [0.05, 86400]");
      }
    } else if (name == "--heartbeat-ms") {
      if (!absl::SimpleAtoi(*v, &f.heartbeat_ms) || f.heartbeat_ms < 1) return bad("must be >= 1");
    } else if (name == "--max-attempts") {
      if (!absl::SimpleAtoi(*v, &f.max_attempts) || f.max_attempts < 1 || f.max_attempts > 100) {
        return bad("must be in [1, 100]");
      }
    } else if (name == "--max-wait-ms") {
      if (!absl::SimpleAtoi(*v, &f.max_wait_ms) || f.max_wait_ms < 0) return bad("must be >= 0");
    } else if (name == "--client-token") {
      f.client_token = *v;
      client_token_set = true;
    } else if (name == "--worker-token") {
      f.worker_token = *v;
      worker_token_set = true;
    } else if (name == "--tls-cert") {
      f.tls_cert = *v;
    } else if (name == "--tls-key") {
      f.tls_key = *v;
    } else if (name == "--metrics-listen") {
      f.metrics_listen = *v;
    } else if (name == "--http-listen") {
      f.http_listen = *v;
    } else if (name == "--http-view-token") {
      f.http_view_token = *v;
      http_view_token_set = true;
    } else if (name == "--log-level") {
      if (*v != "debug" && *v != "info" && *v != "warn" && *v != "error") {
        return bad("must be debug, info, warn or error");
      }
      f.log_level = *v;
    } else if (name == "--db-check") {
      if (*v != "none" && *v != "quick" && *v != "full") return bad("must be none, quick or full");
      f.db_check = *v;
    } else {
      return absl::InvalidArgumentError(absl::StrCat("unknown flag ", name, " (see --help)"));
    }
  }
  if (!client_token_set) {
    if (const char* e = std::getenv("BPMCAL_CLIENT_TOKEN")) f.client_token = e;
  }
  if (!worker_token_set) {
    if (const char* e = std::getenv("BPMCAL_WORKER_TOKEN")) f.worker_token = e;
  }
  if (!http_view_token_set) {
    if (const char* e = std::getenv("BPMCAL_HTTP_VIEW_TOKEN")) f.http_view_token = e;
  }
  if (f.db.empty()) return absl::InvalidArgumentError("--db: required (or BPMCAL_DB)");
  if (f.tls_cert.empty() != f.tls_key.empty()) {
    return absl::InvalidArgumentError("--tls-cert and --tls-key must be given together");
  }
  if (f.listen.empty()) f.listen = net::DefaultLocalAddress();
  if (!net::IsUnixAddress(f.listen, nullptr) && !IsLoopbackAddress(f.listen) &&
      (f.client_token.empty() || f.worker_token.empty())) {
    return absl::InvalidArgumentError(
        absl::StrCat("--listen ", f.listen,
                     " is not a loopback address: --client-token and --worker-token "
                     "(or BPMCAL_CLIENT_TOKEN / BPMCAL_WORKER_TOKEN) are required"));
  }
  if (!f.http_listen.empty() && !IsLoopbackAddress(f.http_listen) && f.client_token.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--http-listen ", f.http_listen,
        " is not a loopback address: --client-token (or BPMCAL_CLIENT_TOKEN) is required"));
  }
  if (!f.http_view_token.empty() &&
      (f.http_view_token == f.client_token || f.http_view_token == f.worker_token)) {
    return absl::InvalidArgumentError("--http-view-token must differ from the other tokens");
  }
  if (f.require_tokens && (f.client_token.empty() || f.worker_token.empty())) {
    return absl::InvalidArgumentError(
        "--require-tokens: --client-token and --worker-token (or BPMCAL_CLIENT_TOKEN / "
        "BPMCAL_WORKER_TOKEN) are required");
  }
  if (!f.client_token.empty() && f.client_token == f.worker_token) {
    return absl::InvalidArgumentError("--client-token and --worker-token must differ (roles)");
  }
  if (f.heartbeat_ms < 0) {
    f.heartbeat_ms = std::max<int64_t>(1, static_cast<int64_t>(f.lease_seconds * 1000 / 4));
  }
  return f;
}

}  // namespace bpmcal::server
