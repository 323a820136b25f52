// The one place absl::Status becomes grpc::Status. Abseil's codes are the gRPC codes
// (absl/status/status.h documents the correspondence), so the code is carried over as is.
#pragma once

#include "absl/status/status.h"
#include "grpcpp/support/status.h"

namespace bpmcal::server {

grpc::Status ToGrpcStatus(const absl::Status& status);

}  // namespace bpmcal::server

// In a gRPC handler: returns the mapped status when `expr` (an absl::Status) is not OK.
#define BPMCAL_RETURN_IF_ERROR(expr)                        \
  do {                                                      \
    if (::absl::Status bpmcal_s = (expr); !bpmcal_s.ok()) { \
      return ::bpmcal::server::ToGrpcStatus(bpmcal_s);      \
    }                                                       \
  } while (0)
