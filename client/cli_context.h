// What every bpmcal CLI command gets: the parsed arguments, the output streams and a stub to
// the coordinator, with the CLI's common error reporting. Commands live in several files
// (commands.cc, job_commands.cc, ...) and share this instead of copying the helpers.
#pragma once

#include <chrono>
#include <ostream>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "bpmcal/v1/service.grpc.pb.h"
#include "client/cli_args.h"

namespace bpmcal::client {

// Deadline of one unary RPC of the CLI.
inline constexpr std::chrono::milliseconds kCliRpcTimeout(10000);

struct CliContext {
  const CliArgs& args;
  std::ostream& out;                   // results (tables, JSON, ids)
  std::ostream& err;                   // diagnostics and progress
  bool tty;                            // err is a terminal: progress is redrawn in place
  v1::CalibrationService::Stub* stub;  // borrowed; valid for the command's duration

  // "bpmcal: WHAT: MESSAGE [CODE]" on err; returns the exit code for the status.
  int Report(const absl::Status& status, const std::string& what) const;
  // "bpmcal: MESSAGE (see bpmcal --help)" on err; returns kExitUsage (2).
  int Usage(const std::string& message) const;
  // Token metadata and the kCliRpcTimeout deadline.
  void Prepare(grpc::ClientContext* context) const;
  // GetJob / GetJobResult; the RPC's status (NOT_FOUND for an unknown id) as absl::Status.
  absl::StatusOr<v1::Job> GetJob(const std::string& id) const;
  absl::StatusOr<v1::GetJobResultResponse> GetJobResult(const std::string& id) const;
};

// True for SUCCEEDED, FAILED and CANCELLED.
bool IsTerminal(v1::JobState state);

// The exit code a finished job's state maps to: 0 SUCCEEDED, 4 FAILED, 5 CANCELLED; also
// prints "bpmcal: job ID FAILED after N attempt(s): ERROR" / "... was CANCELLED" on err.
int ReportFinalState(const CliContext& cli, const v1::Job& job);

}  // namespace bpmcal::client
