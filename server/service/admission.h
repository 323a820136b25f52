// The preamble every handler runs before its own work: count the RPC for a graceful shutdown
// (refused UNAVAILABLE "shutting down" once draining) and check the caller's bearer token for
// the handler's role (UNAUTHENTICATED / PERMISSION_DENIED, auth.h). One helper, so no handler
// can forget either step or do them in another order.
//
//   Admission admit(inflight_, *auth_, *ctx, Role::kClient);
//   if (!admit.ok()) return admit.status();
//
// The object must live for the whole handler (it holds the in-flight count). `inflight` and
// `auth` must outlive it. Not copyable.
#pragma once

#include "grpcpp/server_context.h"
#include "grpcpp/support/status.h"
#include "server/service/auth.h"
#include "server/service/inflight.h"
#include "server/service/status_map.h"

namespace bpmcal::server {

class Admission {
 public:
  Admission(InflightRpcs* inflight, const TokenAuth& auth, const grpc::ServerContext& ctx,
            Role role)
      : scope_(inflight) {
    if (!scope_.admitted()) {
      status_ = grpc::Status(grpc::StatusCode::UNAVAILABLE, "shutting down");
    } else {
      status_ = ToGrpcStatus(auth.Check(ctx, role));
    }
  }
  Admission(const Admission&) = delete;
  Admission& operator=(const Admission&) = delete;

  bool ok() const { return status_.ok(); }
  // OK, or why the call is refused (to be returned as is).
  const grpc::Status& status() const { return status_; }

 private:
  InflightRpcs::Scope scope_;
  grpc::Status status_;
};

}  // namespace bpmcal::server
