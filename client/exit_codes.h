// Exit codes of the bpmcal CLI (also printed by `bpmcal --help`, docs/service.md).
#pragma once

#include "absl/status/status.h"

namespace bpmcal::client {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;     // anything not listed below
inline constexpr int kExitUsage = 2;        // bad command line
inline constexpr int kExitBadInput = 3;     // spec file unreadable/invalid, or INVALID_ARGUMENT
inline constexpr int kExitJobFailed = 4;    // the job ended FAILED
inline constexpr int kExitCancelled = 5;    // the job ended CANCELLED
inline constexpr int kExitUnreachable = 6;  // coordinator unreachable (UNAVAILABLE, deadline)
inline constexpr int kExitAuth = 7;  // token missing/refused (UNAUTHENTICATED/PERMISSION_DENIED)
inline constexpr int kExitNotFound = 8;      // no such job
inline constexpr int kExitOutput = 9;        // the output folder could not be written
inline constexpr int kExitNotFinished = 10;  // fetch: the job has not finished yet

// Maps a failed RPC (or local) status to the exit code above. OK -> kExitOk.
inline int ExitCodeFor(const absl::Status& status) {
  switch (status.code()) {
    case absl::StatusCode::kOk:
      return kExitOk;
    case absl::StatusCode::kInvalidArgument:
    case absl::StatusCode::kFailedPrecondition:
    case absl::StatusCode::kOutOfRange:
    case absl::StatusCode::kResourceExhausted:
      return kExitBadInput;
    case absl::StatusCode::kUnavailable:
    case absl::StatusCode::kDeadlineExceeded:
      return kExitUnreachable;
    case absl::StatusCode::kUnauthenticated:
    case absl::StatusCode::kPermissionDenied:
      return kExitAuth;
    case absl::StatusCode::kNotFound:
      return kExitNotFound;
    default:
      return kExitInternal;
  }
}

}  // namespace bpmcal::client
