#include "server/service/auth.h"

#include <openssl/crypto.h>

#include "absl/strings/match.h"

namespace bpmcal::server {
bool SameToken(const std::string& a, const std::string& b) {
  return !b.empty() && a.size() == b.size() && CRYPTO_memcmp(a.data(), b.data(), a.size()) == 0;
}

absl::Status TokenAuth::Check(const grpc::ServerContext& context, Role role) const {
  const std::string& wanted = role == Role::kClient ? client_token_ : worker_token_;
  const std::string& other = role == Role::kClient ? worker_token_ : client_token_;
  if (wanted.empty()) return absl::OkStatus();
  const auto& md = context.client_metadata();
  auto it = md.find("authorization");
  if (it == md.end()) {
    return absl::UnauthenticatedError("missing 'authorization: Bearer <token>' metadata");
  }
  const std::string value(it->second.data(), it->second.size());
  constexpr char kPrefix[] = "Bearer ";
  if (!absl::StartsWith(value, kPrefix)) {
    return absl::UnauthenticatedError("authorization metadata must be 'Bearer <token>'");
  }
  const std::string token = value.substr(sizeof(kPrefix) - 1);
  if (SameToken(token, wanted)) return absl::OkStatus();
  if (SameToken(token, other)) {
    return absl::PermissionDeniedError(role == Role::kClient
                                           ? "a worker token cannot call CalibrationService"
                                           : "a client token cannot call WorkerService");
  }
  return absl::UnauthenticatedError("unknown token");
}

}  // namespace bpmcal::server
