#include "server/http/http_auth.h"

#include "server/service/auth.h"

namespace bpmcal::server::http {

absl::Status AuthorizeHttp(const HttpTokens& tokens, std::string_view authorization,
                           Access access) {
  const bool open = access == Access::kRead ? tokens.client.empty() && tokens.view.empty()
                                            : tokens.client.empty();
  if (open) return absl::OkStatus();
  constexpr std::string_view kPrefix = "Bearer ";
  if (authorization.substr(0, kPrefix.size()) != kPrefix) {
    return absl::UnauthenticatedError("needs 'Authorization: Bearer <token>'");
  }
  const std::string token(authorization.substr(kPrefix.size()));
  if (SameToken(token, tokens.client)) return absl::OkStatus();
  if (SameToken(token, tokens.view)) {
    if (access == Access::kRead) return absl::OkStatus();
    return absl::PermissionDeniedError(
        "the view token may only read; actions need the client token");
  }
  if (SameToken(token, tokens.worker)) {
    return absl::PermissionDeniedError("a worker token has no access to the dashboard");
  }
  return absl::UnauthenticatedError("unknown token");
}

int HttpStatusOf(const absl::Status& s) {
  switch (s.code()) {
    case absl::StatusCode::kOk:
      return 200;
    case absl::StatusCode::kUnauthenticated:
      return 401;
    case absl::StatusCode::kPermissionDenied:
      return 403;
    case absl::StatusCode::kNotFound:
      return 404;
    case absl::StatusCode::kInvalidArgument:
      return 400;
    case absl::StatusCode::kFailedPrecondition:
      return 409;
    case absl::StatusCode::kUnavailable:
      return 503;
    default:
      return 500;
  }
}

}  // namespace bpmcal::server::http
