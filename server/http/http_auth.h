// Who may do what on the dashboard's HTTP port (docs/dashboard.md "Access"). Requests carry
// "Authorization: Bearer <token>" (the pages send it from the token the user typed).
//
// - Reads (pages' data, event streams): open when neither a client nor a view token is
//   configured; otherwise the client or the view token is required.
// - Actions (pause, resume, cancel): the client role, as in gRPC: open when no client token is
//   configured (loopback only: the coordinator refuses a non-loopback --http-listen without
//   one), otherwise only the client token.
// A missing, malformed or unknown token is UNAUTHENTICATED (HTTP 401); a valid token of a role
// that may not do it (the view token for an action, the worker token for anything) is
// PERMISSION_DENIED (HTTP 403). Tokens compare in constant time. Thread-safe (immutable).
#pragma once

#include <string>
#include <string_view>

#include "absl/status/status.h"

namespace bpmcal::server::http {

struct HttpTokens {
  std::string client;  // --client-token: reads and actions
  std::string view;    // --http-view-token: reads only
  std::string worker;  // --worker-token: nothing on this port (recognised, to answer 403)
};

enum class Access { kRead, kAction };

// `authorization` is the request's Authorization header value ("" when absent).
absl::Status AuthorizeHttp(const HttpTokens& tokens, std::string_view authorization, Access access);

// 401 for UNAUTHENTICATED, 403 for PERMISSION_DENIED, 404 NOT_FOUND, 400 INVALID_ARGUMENT,
// 409 FAILED_PRECONDITION, 503 UNAVAILABLE, 500 otherwise, 200 for OK. Pure.
int HttpStatusOf(const absl::Status& s);

}  // namespace bpmcal::server::http
