#include "client/commands.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "bpmcal/v1/service.grpc.pb.h"
#include "client/campaign_commands.h"
#include "client/cli_context.h"
#include "client/exit_codes.h"
#include "client/format.h"
#include "client/job_commands.h"
#include "client/spec_io.h"
#include "common/formats/bed_file.h"
#include "common/net/connection.h"
#include "common/net/server_address.h"

namespace bpmcal::client {
namespace {

using std::chrono::milliseconds;
using Stub = v1::CalibrationService::Stub;
using net::ConnectionOptions;
using net::MakeChannel;
using net::NormalizeServerAddress;
using net::PrepareContext;
using net::ToAbsl;
using net::WaitUntilReachable;

// How long the first call waits for a connection before saying the coordinator is
// unreachable (issue 6: "within a second or two"); loopback connects in milliseconds.
constexpr milliseconds kConnectTimeout(1500);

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
    const std::string& c = args_.command;
    if (!IsCommand(c)) {
      err_ << "bpmcal: unknown command \"" << c << "\" (see bpmcal --help)\n";
      return kExitUsage;
    }
    // Usage errors first: they need no coordinator.
    if (int usage = CheckUsage(); usage != kExitOk) return usage;
    absl::StatusOr<std::string> address = NormalizeServerAddress(args_.server);
    if (!address.ok()) return Usage(std::string(address.status().message()));
    auto channel = MakeChannel(options);
    if (!channel.ok()) return Report(channel.status(), "connect");
    if (absl::Status reach = WaitUntilReachable(**channel, *address, kConnectTimeout);
        !reach.ok()) {
      err_ << "bpmcal: " << reach.message() << "\n";
      return kExitUnreachable;
    }
    stub_ = v1::CalibrationService::NewStub(*channel);
    cli_.stub = stub_.get();
    if (c == "watch") return WatchCommand(cli_);
    if (c == "fetch") return FetchCommand(cli_);
    if (c == "simulate") return Simulate();
    if (c == "jobs") return Jobs();
    if (c == "job") return ShowJob();
    if (c == "workers") return Workers();
    if (c == "cancel") return Cancel();
    if (c == "campaign") return RunCampaignCommand(args_, *channel, out_, err_);
    return kExitInternal;  // IsCommand() and this list agree
  }

 private:
  static bool IsCommand(const std::string& c) {
    for (const char* known :
         {"simulate", "watch", "fetch", "jobs", "job", "workers", "cancel", "campaign"}) {
      if (c == known) return true;
    }
    return false;
  }
  // Positional arguments per command (stray ones are refused) and flag combinations.
  int CheckUsage() {
    const std::string& c = args_.command;
    const size_t n = args_.positional.size();
    if ((c == "jobs" || c == "workers") && n != 0) {
      return Usage(absl::StrCat(c, ": takes no arguments, got \"", args_.positional[0], "\""));
    }
    if ((c == "job" || c == "cancel" || c == "fetch") && n != 1) {
      return Usage(absl::StrCat(c, ": needs exactly one job ID"));
    }
    if (c == "watch" && n > 1) return Usage("watch: takes at most one job ID");
    if (c == "simulate") {
      if (n != 1) return Usage("simulate: needs exactly one SPEC.json");
      if (args_.no_wait && !args_.Value("--out").empty()) {
        return Usage(
            "simulate: --no-wait returns before there is a result, so --out would be "
            "ignored; drop one (later: bpmcal fetch ID --out DIR)");
      }
      if (args_.Value("--out").empty() && !args_.no_wait) {
        return Usage("simulate: --out DIR is required (or --no-wait)");
      }
    }
    if (args_.vtk && c != "fetch") return Usage("--vtk: only for fetch");
    return kExitOk;
  }
  int Report(const absl::Status& status, const std::string& what) {
    return cli_.Report(status, what);
  }
  int Usage(const std::string& message) { return cli_.Usage(message); }
  void Prepare(grpc::ClientContext* context) { cli_.Prepare(context); }
  absl::StatusOr<v1::Job> GetJob(const std::string& id) { return cli_.GetJob(id); }

  int Jobs() {
    v1::ListJobsRequest request;
    if (const std::string s = args_.Value("--state"); !s.empty()) {
      v1::JobState state;
      if (!ParseState(s, &state)) return Usage(absl::StrCat("--state: unknown state \"", s, "\""));
      request.set_state(state);
    }
    if (const std::string l = args_.Value("--limit"); !l.empty()) {
      uint32_t limit = 0;
      if (!absl::SimpleAtoi(l, &limit) || limit == 0)
        return Usage("--limit: must be a positive integer");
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
    // GetJobResult carries the job and, once it SUCCEEDED, the result whose facts are shown.
    auto response = cli_.GetJobResult(args_.positional[0]);
    if (!response.ok()) return Report(response.status(), "job");
    const v1::SimulationResult* result = response->has_result() ? &response->result() : nullptr;
    if (args_.json) {
      v1::GetJobResponse r;
      *r.mutable_job() = response->job();
      out_ << (result ? ToJsonObject({{"job", &response->job()}, {"facts", &result->facts()}})
                      : ToJson(r));
    } else {
      out_ << JobDetail(response->job()) << (result ? ResultDetail(*result) : "");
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
    // A finished job cannot be cancelled: say so instead of echoing its state.
    auto before = GetJob(args_.positional[0]);
    if (!before.ok()) return Report(before.status(), "cancel");
    if (IsTerminal(before->state())) {
      err_ << "bpmcal: job " << before->id() << " already ended " << StateName(before->state())
           << "; nothing to cancel\n";
      if (args_.json) {
        v1::CancelJobResponse same_shape;
        *same_shape.mutable_job() = *before;
        out_ << ToJson(same_shape);
      }
      return kExitOk;
    }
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
      const v1::Job& job = response.job();
      out_ << job.id() << " "
           << (job.state() == v1::JOB_STATE_CANCELLED
                   ? "CANCELLED"
                   : StateName(job.state()) +
                         " (cancel requested: the worker stops it at its "
                         "next heartbeat)")
           << "\n";
    }
    return kExitOk;
  }

  // PutArtifact of a bed file in 1 MiB chunks; the coordinator checks the hash.
  int UploadArtifact(const std::string& bytes, const std::string& sha256) {
    grpc::ClientContext context;
    Prepare(&context);
    v1::PutArtifactResponse response;
    std::unique_ptr<grpc::ClientWriter<v1::PutArtifactChunk>> writer =
        stub_->PutArtifact(&context, &response);
    constexpr std::size_t kChunk = 1u << 20;
    for (std::size_t at = 0; at == 0 || at < bytes.size(); at += kChunk) {
      v1::PutArtifactChunk chunk;
      if (at == 0) {
        chunk.set_kind(kBedArtifactKind);
        chunk.set_sha256(sha256);
      }
      chunk.set_data(bytes.substr(at, kChunk));
      if (!writer->Write(chunk)) break;
    }
    writer->WritesDone();
    if (grpc::Status s = writer->Finish(); !s.ok()) return Report(ToAbsl(s), "uploading the bed");
    err_ << "bed " << sha256 << " stored (" << response.size_bytes() << " bytes)\n";
    return kExitOk;
  }

  int Simulate() {
    const std::string out_dir = args_.Value("--out");
    milliseconds poll(500);
    if (const std::string p = args_.Value("--poll-ms"); !p.empty()) {
      int ms = 0;
      if (!absl::SimpleAtoi(p, &ms) || ms < 10) return Usage("--poll-ms: must be an integer >= 10");
      poll = milliseconds(ms);
    }
    if (!out_dir.empty()) {
      if (absl::Status o = CheckOutputFolder(out_dir, args_.overwrite); !o.ok()) {
        err_ << "bpmcal: --out " << out_dir << ": " << o.message()
             << (absl::IsFailedPrecondition(o) ? " (use --overwrite to replace it)" : "") << "\n";
        return kExitOutput;
      }
    }
    const std::string& spec_path = args_.positional[0];
    absl::StatusOr<v1::SimulationSpec> spec;
    if (const std::string bed = args_.Value("--bed"); !bed.empty()) {
      absl::StatusOr<BedCompactionFiles> files = LoadBedCompactionFiles(spec_path, bed);
      if (!files.ok()) {
        err_ << "bpmcal: " << files.status().message() << "\n";
        return kExitBadInput;
      }
      if (int code = UploadArtifact(files->bytes, files->sha256); code != kExitOk) return code;
      spec = std::move(files->spec);
    } else {
      spec = LoadSpec(spec_path, args_.Value("--scenario"));
    }
    if (!spec.ok()) {
      err_ << "bpmcal: " << spec.status().message() << "\n";
      return kExitBadInput;
    }
    v1::SubmitSimulationRequest request;
    *request.mutable_spec() = *std::move(spec);
    request.set_name(args_.Value("--name", DefaultJobName(spec_path)));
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
    auto final_job = WaitForJob(cli_, id, poll);
    if (!final_job.ok()) return Report(final_job.status(), "waiting for job " + id);
    if (args_.json) out_ << ToJson(*final_job);
    if (int code = ReportFinalState(cli_, *final_job); code != kExitOk) return code;
    v1::GetJobResultRequest result_request;
    result_request.set_id(id);
    v1::GetJobResultResponse result;
    grpc::ClientContext context;
    Prepare(&context);
    s = stub_->GetJobResult(&context, result_request, &result);
    if (!s.ok()) return Report(ToAbsl(s), "fetching the result of " + id);
    // spec.json records the input as submitted, like `bpmcal-sim run`.
    if (absl::Status w =
            WriteResultFolder(result.result(), &request.spec(), out_dir, args_.overwrite);
        !w.ok()) {
      err_ << "bpmcal: writing " << out_dir << ": " << w.message() << "\n";
      return kExitOutput;
    }
    if (!args_.json) {
      out_ << id << " SUCCEEDED: " << ResultSummaryLine(result.result()) << "; wrote " << out_dir
           << "/{curve.csv,bond_stats.csv,summary.json,spec.json}\n";
    }
    return kExitOk;
  }

  const CliArgs& args_;
  std::ostream& out_;
  std::ostream& err_;
  const bool tty_;
  std::unique_ptr<Stub> stub_;
  CliContext cli_{args_, out_, err_, tty_, nullptr};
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
