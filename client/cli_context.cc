#include "client/cli_context.h"

#include "client/exit_codes.h"
#include "common/net/connection.h"

namespace bpmcal::client {

using net::PrepareContext;
using net::ToAbsl;

int CliContext::Report(const absl::Status& status, const std::string& what) const {
  err << "bpmcal: " << what << ": " << status.message() << " ["
      << absl::StatusCodeToString(status.code()) << "]\n";
  return ExitCodeFor(status);
}

int CliContext::Usage(const std::string& message) const {
  err << "bpmcal: " << message << " (see bpmcal --help)\n";
  return kExitUsage;
}

void CliContext::Prepare(grpc::ClientContext* context) const {
  PrepareContext(context, args.token, kCliRpcTimeout);
}

absl::StatusOr<v1::Job> CliContext::GetJob(const std::string& id) const {
  v1::GetJobRequest request;
  request.set_id(id);
  v1::GetJobResponse response;
  grpc::ClientContext context;
  Prepare(&context);
  grpc::Status s = stub->GetJob(&context, request, &response);
  if (!s.ok()) return ToAbsl(s);
  return response.job();
}

absl::StatusOr<v1::GetJobResultResponse> CliContext::GetJobResult(const std::string& id) const {
  v1::GetJobResultRequest request;
  request.set_id(id);
  v1::GetJobResultResponse response;
  grpc::ClientContext context;
  Prepare(&context);
  grpc::Status s = stub->GetJobResult(&context, request, &response);
  if (!s.ok()) return ToAbsl(s);
  return response;
}

bool IsTerminal(v1::JobState s) {
  return s == v1::JOB_STATE_SUCCEEDED || s == v1::JOB_STATE_FAILED || s == v1::JOB_STATE_CANCELLED;
}

int ReportFinalState(const CliContext& cli, const v1::Job& job) {
  if (job.state() == v1::JOB_STATE_FAILED) {
    cli.err << "bpmcal: job " << job.id() << " FAILED after " << job.attempts()
            << " attempt(s): " << job.error() << "\n";
    return kExitJobFailed;
  }
  if (job.state() == v1::JOB_STATE_CANCELLED) {
    cli.err << "bpmcal: job " << job.id() << " was CANCELLED\n";
    return kExitCancelled;
  }
  return kExitOk;
}

}  // namespace bpmcal::client
