#include "client/commands.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "bpmcal/v1/service.grpc.pb.h"
#include "client/connection.h"
#include "client/exit_codes.h"
#include "client/format.h"
#include "client/spec_io.h"

namespace bpmcal::client {
namespace {

using std::chrono::milliseconds;
using Stub = v1::CalibrationService::Stub;

constexpr milliseconds kRpcTimeout(10000);
// How long `simulate` keeps polling through an unreachable coordinator (it may be
// restarting) before giving up with exit code 6.
constexpr milliseconds kUnreachableBudget(60000);

bool IsTerminal(v1::JobState s) {
  return s == v1::JOB_STATE_SUCCEEDED || s == v1::JOB_STATE_FAILED || s == v1::JOB_STATE_CANCELLED;
}

// A random 128-bit hex key: a retried SubmitSimulation within one invocation is deduplicated
// by the coordinator, while running `simulate` twice submits twice.
std::string RandomKey() {
  std::ifstream urandom("/dev/urandom", std::ios::binary);
  unsigned char bytes[16] = {};
  urandom.read(reinterpret_cast<char*>(bytes), sizeof(bytes));
  std::string key;
  for (unsigned char b : bytes) absl::StrAppend(&key, absl::Hex(b, absl::kZeroPad2));
  return key;
}

class Cli {
 public:
  Cli(const CliArgs& args, std::ostream& out, std::ostream& err, bool err_is_tty)
      : args_(args), out_(out), err_(err), tty_(err_is_tty) {}

  int Run() {
    ConnectionOptions options;
    options.server = args_.server;
    options.token = args_.token;
    options.tls_ca_file = args_.tls_ca;
    auto channel = MakeChannel(options);
    if (!channel.ok()) return Report(channel.status(), "connect");
    stub_ = v1::CalibrationService::NewStub(*channel);
    const std::string& c = args_.command;
    if (c == "simulate") return Simulate();
    if (c == "jobs") return Jobs();
    if (c == "job") return ShowJob();
    if (c == "workers") return Workers();
    if (c == "cancel") return Cancel();
    err_ << "bpmcal: unknown command \"" << c << "\" (see bpmcal --help)\n";
    return kExitUsage;
  }

 private:
  int Report(const absl::Status& status, const std::string& what) {
    err_ << "bpmcal: " << what << ": " << status.message() << " ["
         << absl::StatusCodeToString(status.code()) << "]\n";
    return ExitCodeFor(status);
  }
  int Usage(const std::string& message) {
    err_ << "bpmcal: " << message << " (see bpmcal --help)\n";
    return kExitUsage;
  }
  void Prepare(grpc::ClientContext* context) { PrepareContext(context, args_.token, kRpcTimeout); }

  absl::StatusOr<v1::Job> GetJob(const std::string& id) {
    v1::GetJobRequest request;
    request.set_id(id);
    v1::GetJobResponse response;
    grpc::ClientContext context;
    Prepare(&context);
    grpc::Status s = stub_->GetJob(&context, request, &response);
    if (!s.ok()) return ToAbsl(s);
    return response.job();
  }

  int Jobs() {
    v1::ListJobsRequest request;
    if (const std::string s = args_.Value("--state"); !s.empty()) {
      v1::JobState state;
      if (!ParseState(s, &state)) return Usage(absl::StrCat("--state: unknown state \"", s, "\""));
      request.set_state(state);
    }
    if (const std::string l = args_.Value("--limit"); !l.empty()) {
      uint32_t limit = 0;
      if (!absl::SimpleAtoi(l, &limit) || limit == 0) return Usage("--limit: must be a positive integer");
      request.set_limit(limit);
    }
    v1::ListJobsResponse response;
    grpc::ClientContext context;
    Prepare(&context);
    grpc::Status s = stub_->ListJobs(&context, request, &response);
    if (!s.ok()) return Report(ToAbsl(s), "jobs");
    out_ << (args_.json ? ToJson(response) : JobsTable(response));
    return kExitOk;
  }

  int ShowJob() {
    if (args_.positional.size() != 1) return Usage("job: needs exactly one job ID");
    auto job = GetJob(args_.positional[0]);
    if (!job.ok()) return Report(job.status(), "job");
    if (args_.json) {
      v1::GetJobResponse r;
      *r.mutable_job() = *job;
      out_ << ToJson(r);
    } else {
      out_ << JobDetail(*job);
    }
    return kExitOk;
  }

  int Workers() {
    v1::ListWorkersResponse response;
    grpc::ClientContext context;
    Prepare(&context);
    grpc::Status s = stub_->ListWorkers(&context, v1::ListWorkersRequest(), &response);
    if (!s.ok()) return Report(ToAbsl(s), "workers");
    out_ << (args_.json ? ToJson(response) : WorkersTable(response));
    return kExitOk;
  }

  int Cancel() {
    if (args_.positional.size() != 1) return Usage("cancel: needs exactly one job ID");
    v1::CancelJobRequest request;
    request.set_id(args_.positional[0]);
    v1::CancelJobResponse response;
    grpc::ClientContext context;
    Prepare(&context);
    grpc::Status s = stub_->CancelJob(&context, request, &response);
    if (!s.ok()) return Report(ToAbsl(s), "cancel");
    if (args_.json) {
      out_ << ToJson(response);
    } else {
      out_ << response.job().id() << " " << StateName(response.job().state())
           << (response.job().cancel_requested() ? " (cancel requested)" : "") << "\n";
    }
    return kExitOk;
  }

  int Simulate() {
    if (args_.positional.size() != 1) return Usage("simulate: needs exactly one SPEC.json");
    const std::string out_dir = args_.Value("--out");
    if (out_dir.empty() && !args_.no_wait) return Usage("simulate: --out DIR is required");
    int poll_ms = 500;
    if (const std::string p = args_.Value("--poll-ms"); !p.empty() &&
        (!absl::SimpleAtoi(p, &poll_ms) || poll_ms < 10)) {
      return Usage("--poll-ms: must be an integer >= 10");
    }
    if (!out_dir.empty()) {
      if (absl::Status o = CheckOutputFolder(out_dir, args_.overwrite); !o.ok()) {
        err_ << "bpmcal: --out " << out_dir << ": " << o.message()
             << (absl::IsFailedPrecondition(o) ? " (use --overwrite to replace it)" : "") << "\n";
        return kExitOutput;
      }
    }
    const std::string& spec_path = args_.positional[0];
    auto spec = LoadSpec(spec_path, args_.Value("--scenario"));
    if (!spec.ok()) {
      err_ << "bpmcal: " << spec.status().message() << "\n";
      return kExitBadInput;
    }
    v1::SubmitSimulationRequest request;
    *request.mutable_spec() = *std::move(spec);
    request.set_name(args_.Value("--name", std::filesystem::path(spec_path).stem().string()));
    request.set_idempotency_key(RandomKey());
    v1::SubmitSimulationResponse response;
    grpc::Status s;
    // Retried (same idempotency key) while the coordinator is briefly away: 5 attempts with
    // 0.2, 0.4, 0.8, 1.6 s between them, and no wait after the last (exit 6 at once).
    constexpr int kSubmitAttempts = 5;
    int attempts = 0;
    while (true) {
      grpc::ClientContext context;
      Prepare(&context);
      s = stub_->SubmitSimulation(&context, request, &response);
      if (s.error_code() != grpc::StatusCode::UNAVAILABLE || ++attempts == kSubmitAttempts) break;
      std::this_thread::sleep_for(milliseconds(200 << (attempts - 1)));
    }
    if (!s.ok()) {
      return Report(ToAbsl(s), attempts == kSubmitAttempts
                                   ? absl::StrCat("simulate (", attempts, " attempts)")
                                   : std::string("simulate"));
    }
    const std::string id = response.job().id();
    if (args_.no_wait) {
      if (args_.json) {
        out_ << ToJson(response);
      } else {
        out_ << id << "\n";
      }
      return kExitOk;
    }
    err_ << "submitted job " << id << " (" << request.name() << ")\n";
    auto final_job = Wait(id, milliseconds(poll_ms));
    if (!final_job.ok()) return Report(final_job.status(), "waiting for job " + id);
    if (args_.json) {
      v1::GetJobResponse r;
      *r.mutable_job() = *final_job;
      out_ << ToJson(r);
    }
    if (final_job->state() == v1::JOB_STATE_FAILED) {
      err_ << "bpmcal: job " << id << " FAILED after " << final_job->attempts()
           << " attempt(s): " << final_job->error() << "\n";
      return kExitJobFailed;
    }
    if (final_job->state() == v1::JOB_STATE_CANCELLED) {
      err_ << "bpmcal: job " << id << " was CANCELLED\n";
      return kExitCancelled;
    }
    v1::GetJobResultRequest result_request;
    result_request.set_id(id);
    v1::GetJobResultResponse result;
    grpc::ClientContext context;
    Prepare(&context);
    s = stub_->GetJobResult(&context, result_request, &result);
    if (!s.ok()) return Report(ToAbsl(s), "fetching the result of " + id);
    if (absl::Status w = WriteResultFolder(result.result(), out_dir, args_.overwrite); !w.ok()) {
      err_ << "bpmcal: writing " << out_dir << ": " << w.message() << "\n";
      return kExitOutput;
    }
    if (!args_.json) {
      out_ << id << " SUCCEEDED: " << result.result().curve_size() << " curve points, "
           << result.result().facts().steps() << " steps; wrote " << out_dir
           << "/{curve.csv,bond_stats.csv,summary.json}\n";
    }
    return kExitOk;
  }

  // Polls GetJob until the job is terminal. A progress bar on a terminal (redrawn in place);
  // otherwise a line per state change or per 10 % of progress.
  absl::StatusOr<v1::Job> Wait(const std::string& id, milliseconds poll) {
    auto unreachable_since = std::chrono::steady_clock::time_point::min();
    v1::JobState last_state = v1::JOB_STATE_UNSPECIFIED;
    int last_decile = -1;
    for (;;) {
      auto job = GetJob(id);
      if (!job.ok()) {
        if (ExitCodeFor(job.status()) != kExitUnreachable) return job.status();
        const auto now = std::chrono::steady_clock::now();
        if (unreachable_since == std::chrono::steady_clock::time_point::min()) {
          unreachable_since = now;
          err_ << (tty_ ? "\n" : "") << "coordinator unreachable, retrying: "
               << job.status().message() << "\n";
        } else if (now - unreachable_since > kUnreachableBudget) {
          return job.status();
        }
      } else {
        unreachable_since = std::chrono::steady_clock::time_point::min();
        // A job too short for a heartbeat never reported progress: show a success as done.
        if (job->state() == v1::JOB_STATE_SUCCEEDED) job->mutable_progress()->set_fraction(1.0);
        const int decile = static_cast<int>(job->progress().fraction() * 10);
        if (tty_) {
          err_ << "\r" << ProgressLine(*job, 30) << "\033[K" << std::flush;
        } else if (job->state() != last_state || decile != last_decile) {
          err_ << ProgressLine(*job, 20) << "\n";
        }
        last_state = job->state();
        last_decile = decile;
        if (IsTerminal(job->state())) {
          if (tty_) err_ << "\n";
          return job;
        }
      }
      std::this_thread::sleep_for(poll);
    }
  }

  const CliArgs& args_;
  std::ostream& out_;
  std::ostream& err_;
  const bool tty_;
  std::unique_ptr<Stub> stub_;
};

}  // namespace

int RunCommand(const CliArgs& args, std::ostream& out, std::ostream& err, bool err_is_tty) {
  if (args.help) {
    out << CliUsage();
    return kExitOk;
  }
  try {
    return Cli(args, out, err, err_is_tty).Run();
  } catch (const std::exception& e) {
    err << "bpmcal: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}

}  // namespace bpmcal::client
