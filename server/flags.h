// Command line of bpmcal-coordinator (see --help; tests and the worker engineer rely on it).
#pragma once

#include <string>

#include "absl/status/statusor.h"

namespace bpmcal::server {

struct CoordinatorFlags {
  std::string db;         // required; or env BPMCAL_DB
  std::string listen;     // unix:PATH or host:port (port 0 = pick a free one); or env
                          // BPMCAL_LISTEN; default net::DefaultLocalAddress() (the per-user socket)
  std::string port_file;  // written with "<port>\n" once serving
  double lease_seconds = 30.0;
  int64_t heartbeat_ms = -1;  // -1 -> lease / 4
  unsigned max_attempts = 3;
  int64_t max_wait_ms = 30000;
  std::string client_token;  // or env BPMCAL_CLIENT_TOKEN
  std::string worker_token;  // or env BPMCAL_WORKER_TOKEN
  std::string tls_cert;
  std::string tls_key;
  // Refuse to serve without both tokens on any address, loopback and Unix sockets included: a
  // system-wide coordinator (the systemd unit) serves every user of the host.
  bool require_tokens = false;
  std::string metrics_listen;   // "" = no metrics endpoint
  std::string http_listen;      // "" = no dashboard (docs/dashboard.md)
  std::string http_view_token;  // or env BPMCAL_HTTP_VIEW_TOKEN: dashboard reads only
  std::string log_level = "info";
  std::string db_check = "quick";  // none | quick | full (PRAGMA quick_check / integrity_check)
  bool help = false;
  bool version = false;  // --version
};

// Exit codes of bpmcal-coordinator (--help, docs/service.md). 2 and 3 are configuration
// errors that a restart cannot fix (systemd: RestartPreventExitStatus=2 3).
inline constexpr int kCoordinatorExitOk = 0;
inline constexpr int kCoordinatorExitStartup = 1;   // port in use, unreadable certificate, ...
inline constexpr int kCoordinatorExitUsage = 2;     // bad command line
inline constexpr int kCoordinatorExitDatabase = 3;  // database cannot be opened or migrated

extern const char kCoordinatorUsage[];

// Parses argv (both "--flag value" and "--flag=value"). INVALID_ARGUMENT naming the flag for
// unknown flags, stray arguments, missing values, bad numbers, a missing --db, or a TCP
// --listen that is not loopback without both tokens (a unix: socket needs none: its mode 0600
// is the access control), missing tokens with --require-tokens, or a non-loopback
// --http-listen without --client-token. Reads BPMCAL_DB, BPMCAL_LISTEN and the token variables
// (BPMCAL_CLIENT_TOKEN, BPMCAL_WORKER_TOKEN, BPMCAL_HTTP_VIEW_TOKEN) when the flags are absent.
absl::StatusOr<CoordinatorFlags> ParseCoordinatorFlags(int argc, char** argv);

// True for a literal address in 127.0.0.0/8, ::1, or "localhost" (the host part of
// "host:port" or "[v6]:port").
bool IsLoopbackAddress(const std::string& listen);

}  // namespace bpmcal::server
