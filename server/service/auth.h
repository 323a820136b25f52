// Bearer-token roles (architecture.md principle 8). Tokens arrive as gRPC metadata
// "authorization: Bearer <token>".
//
// - A role with no configured token is open (loopback deployments; the coordinator refuses a
//   non-loopback --listen without both tokens).
// - Missing, malformed or unknown token -> UNAUTHENTICATED; the other role's valid token ->
//   PERMISSION_DENIED.
// Tokens are compared in constant time. Thread-safe (immutable after construction).
#pragma once

#include <string>

#include "absl/status/status.h"
#include "grpcpp/server_context.h"

namespace bpmcal::server {

// True when `token` equals the configured token `expected` (never for an empty `expected`),
// compared in constant time. Also used by the dashboard's HTTP authorisation (server/http).
bool SameToken(const std::string& token, const std::string& expected);

enum class Role { kClient, kWorker };

class TokenAuth {
 public:
  TokenAuth(std::string client_token, std::string worker_token)
      : client_token_(std::move(client_token)), worker_token_(std::move(worker_token)) {}

  absl::Status Check(const grpc::ServerContext& context, Role role) const;

 private:
  const std::string client_token_;
  const std::string worker_token_;
};

}  // namespace bpmcal::server
