// The client side of a connection to bpmcal-coordinator, shared by the bpmcal CLI, the
// worker and the service benchmark: channel construction (plaintext or TLS), per-call
// metadata (bearer token) and deadlines, grpc::Status -> absl::Status.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/net/default_address.h"

namespace bpmcal::net {

struct ConnectionOptions {
  std::string server = DefaultLocalAddress();  // unix:PATH or host:port
  std::string token;        // sent as "authorization: Bearer <token>"; empty = none
  std::string tls_ca_file;  // PEM roots; empty = plaintext
  // Reconnect backoff of the channel, ms. gRPC's default grows to 120 s; a worker must notice
  // a restarted coordinator within about a second, so the maximum is kept short.
  int max_reconnect_backoff_ms = 1000;
};

// Creates a channel to options.server, normalised by NormalizeServerAddress (server_address.h:
// "host" means port 7400). Returns INVALID_ARGUMENT for an empty or malformed address and
// NOT_FOUND / FAILED_PRECONDITION when the CA file cannot be read. Does not connect (the
// first call does). The channel is thread-safe and may be shared.
absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const ConnectionOptions& options);

// Sets the bearer token (if any) and a deadline `timeout` from now on `context`.
void PrepareContext(grpc::ClientContext* context, const std::string& token,
                    std::chrono::milliseconds timeout);

// grpc::Status -> absl::Status (the codes are the same numbers).
absl::Status ToAbsl(const grpc::Status& status);

// Reads the environment variable `name`; `fallback` when unset or empty.
std::string EnvOr(const char* name, const std::string& fallback);

}  // namespace bpmcal::net
