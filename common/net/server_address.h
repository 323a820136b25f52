// The coordinator's address as users type it (--server, BPMCAL_SERVER), and the one-line
// "unreachable" diagnosis. Shared by the CLI, the worker and the service benchmark.
#pragma once

#include <chrono>
#include <string>

#include <grpcpp/grpcpp.h>
#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace bpmcal::net {

// The coordinator's port when an address names none (docs/service.md).
inline constexpr int kDefaultPort = 7400;

// host:port for gRPC. "host" -> "host:7400", ":7400" and "7400" -> "127.0.0.1:7400",
// "[::1]" and "::1" -> "[::1]:7400", "host:port" unchanged; a gRPC URI ("dns:///h:1",
// "unix:/path", "ipv4:...") passes through. INVALID_ARGUMENT for an empty address, an empty
// host before a port with text after it, or a port that is not an integer in [1, 65535]. Pure.
absl::StatusOr<std::string> NormalizeServerAddress(const std::string& address);

// Waits for `channel` to connect. OK once connected; otherwise UNAVAILABLE with one line:
// "cannot reach the coordinator at ADDR within N s: is bpmcal-coordinator running on ADDR?
// (set --server or BPMCAL_SERVER; with TLS, --tls-ca)". A refused connection is reported after
// `timeout`; one still being set up (a slow handshake on a loaded host, or a firewall that
// drops packets) after at most 15 s. Blocking; thread-safe (the channel is).
absl::Status WaitUntilReachable(grpc::Channel& channel, const std::string& address,
                                std::chrono::milliseconds timeout);

}  // namespace bpmcal::net
