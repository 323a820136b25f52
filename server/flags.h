// Command line of bpmcal-coordinator (see --help; tests and the worker engineer rely on it).
#pragma once

#include <string>

#include "absl/status/statusor.h"

namespace bpmcal::server {

struct CoordinatorFlags {
  std::string db;                         // required
  std::string listen;  // host:port (port 0 = pick a free one) or unix:PATH; default
                       // DefaultLocalAddress() (proto/default_address.h)
  std::string port_file;                  // written with "<port>\n" once serving
  double lease_seconds = 30.0;
  int64_t heartbeat_ms = -1;  // -1 -> lease / 4
  unsigned max_attempts = 3;
  int64_t max_wait_ms = 30000;
  std::string client_token;  // or env BPMCAL_CLIENT_TOKEN
  std::string worker_token;  // or env BPMCAL_WORKER_TOKEN
  std::string tls_cert;
  std::string tls_key;
  std::string log_level = "info";
  std::string db_check = "quick";  // none | quick | full (PRAGMA quick_check / integrity_check)
  bool help = false;
};

extern const char kCoordinatorUsage[];

// Parses argv (both "--flag value" and "--flag=value"). INVALID_ARGUMENT naming the flag for
// unknown flags, missing values, bad numbers, a missing --db, or a TCP --listen that is not
// loopback without both tokens (a unix: socket needs none: its mode 0600 is the control). Reads the token environment variables when the flags are absent.
absl::StatusOr<CoordinatorFlags> ParseCoordinatorFlags(int argc, char** argv);

// True for a literal address in 127.0.0.0/8, ::1, or "localhost" (the host part of
// "host:port" or "[v6]:port").
bool IsLoopbackAddress(const std::string& listen);

}  // namespace bpmcal::server
