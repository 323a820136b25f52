#include "client/campaign_commands.h"

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "bpmcal/v1/service.grpc.pb.h"
#include "client/exit_codes.h"
#include "client/format.h"
#include "common/net/connection.h"
#include "google/protobuf/util/json_util.h"
#ifdef BPMCAL_HAVE_EXPERIMENT_IMPORT
#include "common/experiment/import.h"
#endif

namespace bpmcal::client {
namespace {

using net::PrepareContext;
using net::ToAbsl;
using std::chrono::milliseconds;
constexpr milliseconds kRpcTimeout(30000);
// watch keeps re-attaching through an unreachable coordinator (a restart) this long.
constexpr milliseconds kUnreachableBudget(120000);

std::string StateOf(v1::CampaignState s) {
  std::string n = v1::CampaignState_Name(s);
  return n.substr(std::string("CAMPAIGN_STATE_").size());
}
std::string TrialStateOf(v1::TrialState s) {
  std::string n = v1::TrialState_Name(s);
  return n.substr(std::string("TRIAL_STATE_").size());
}
bool Final(v1::CampaignState s) {
  return s == v1::CAMPAIGN_STATE_SUCCEEDED || s == v1::CAMPAIGN_STATE_FAILED ||
         s == v1::CAMPAIGN_STATE_CANCELLED;
}
int ExitForState(v1::CampaignState s) {
  if (s == v1::CAMPAIGN_STATE_FAILED) return kExitJobFailed;
  if (s == v1::CAMPAIGN_STATE_CANCELLED) return kExitCancelled;
  return kExitOk;
}
// Round-trip precision for files; 6 significant digits for tables.
std::string Exact(double v) { return absl::StrFormat("%.17g", v); }
std::string Short(double v) { return absl::StrFormat("%.6g", v); }

class CampaignCli {
 public:
  CampaignCli(const CliArgs& args, std::shared_ptr<grpc::Channel> channel, std::ostream& out,
              std::ostream& err)
      : args_(args), stub_(v1::CalibrationService::NewStub(channel)), out_(out), err_(err) {}

  int Run() {
    if (args_.positional.empty()) return Usage("campaign: needs a subcommand");
    const std::string& c = args_.positional[0];
    if (c == "submit") return Submit();
    if (c == "list") return List();
    if (args_.positional.size() != 2) return Usage(absl::StrCat("campaign ", c, ": needs one ID"));
    id_ = args_.positional[1];
    if (c == "show") return Show();
    if (c == "watch") return Watch();
    if (c == "pause" || c == "resume" || c == "cancel") return Control(c);
    if (c == "trials") return Trials();
    if (c == "best") return Best();
    if (c == "export") return Export(args_.Value("--out"));
    if (c == "plot") return Plot();
    return Usage(absl::StrCat("campaign: unknown subcommand \"", c, "\""));
  }

 private:
  int Report(const absl::Status& s, const std::string& what) {
    err_ << "bpmcal: " << what << ": " << s.message() << " [" << absl::StatusCodeToString(s.code())
         << "]\n";
    return ExitCodeFor(s);
  }
  int Usage(const std::string& m) {
    err_ << "bpmcal: " << m << " (see bpmcal --help)\n";
    return kExitUsage;
  }
  void Prepare(grpc::ClientContext* ctx) { PrepareContext(ctx, args_.token, kRpcTimeout); }

  absl::StatusOr<v1::Campaign> GetCampaign() {
    v1::GetCampaignRequest req;
    req.set_id(id_);
    v1::GetCampaignResponse resp;
    grpc::ClientContext ctx;
    Prepare(&ctx);
    grpc::Status s = stub_->GetCampaign(&ctx, req, &resp);
    if (!s.ok()) return ToAbsl(s);
    return resp.campaign();
  }
  absl::StatusOr<std::vector<v1::Trial>> GetTrials() {
    v1::ListTrialsRequest req;
    req.set_campaign_id(id_);
    v1::ListTrialsResponse resp;
    grpc::ClientContext ctx;
    Prepare(&ctx);
    grpc::Status s = stub_->ListTrials(&ctx, req, &resp);
    if (!s.ok()) return ToAbsl(s);
    return std::vector<v1::Trial>(resp.trials().begin(), resp.trials().end());
  }

  // Reads the campaign file; imports experiments given by source only (curve empty).
  absl::StatusOr<v1::CampaignSpec> LoadCampaign(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot read"));
    std::stringstream ss;
    ss << in.rdbuf();
    v1::CampaignSpec spec;
    google::protobuf::util::JsonParseOptions options;
    auto parsed = google::protobuf::util::JsonStringToMessage(ss.str(), &spec, options);
    if (!parsed.ok()) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": ", std::string(parsed.message())));
    }
    const std::filesystem::path base = std::filesystem::path(path).parent_path();
    for (int e = 0; e < spec.experiments_size(); ++e) {
      v1::Experiment* x = spec.mutable_experiments(e)->mutable_experiment();
      if (x->curve().x_size() > 0) continue;
      if (x->source().files_size() == 0) {
        return absl::InvalidArgumentError(absl::StrCat(path, ": spec.experiments[", e,
                                                       "].experiment: needs a curve or a source"));
      }
#ifdef BPMCAL_HAVE_EXPERIMENT_IMPORT
      absl::StatusOr<v1::Experiment> imported = ImportExperiment(*x, base);
      if (!imported.ok()) {
        return absl::Status(imported.status().code(),
                            absl::StrCat(path, ": spec.experiments[", e,
                                         "].experiment.source: ", imported.status().message()));
      }
      *x = std::move(*imported);
#else
      return absl::UnimplementedError(absl::StrCat(
          path, ": spec.experiments[", e,
          "].experiment.source: this bpmcal was built without experiment import; give the "
          "imported curve"));
#endif
    }
    return spec;
  }

  int Submit() {
    if (args_.positional.size() != 2) return Usage("campaign submit: needs one FILE");
    absl::StatusOr<v1::CampaignSpec> spec = LoadCampaign(args_.positional[1]);
    if (!spec.ok()) {
      err_ << "bpmcal: " << spec.status().message() << "\n";
      return kExitBadInput;
    }
    v1::CreateCampaignRequest req;
    *req.mutable_spec() = std::move(*spec);
    v1::CreateCampaignResponse resp;
    grpc::ClientContext ctx;
    Prepare(&ctx);
    grpc::Status s = stub_->CreateCampaign(&ctx, req, &resp);
    if (!s.ok()) return Report(ToAbsl(s), "campaign submit");
    id_ = resp.campaign().id();
    out_ << id_ << "\n" << std::flush;
    if (args_.Value("--wait").empty()) return kExitOk;
    return Watch();
  }

  int List() {
    v1::ListCampaignsResponse resp;
    grpc::ClientContext ctx;
    Prepare(&ctx);
    grpc::Status s = stub_->ListCampaigns(&ctx, v1::ListCampaignsRequest(), &resp);
    if (!s.ok()) return Report(ToAbsl(s), "campaign list");
    if (args_.json) {
      out_ << ToJson(resp);
      return kExitOk;
    }
    out_ << absl::StrFormat("%-14s  %-10s  %9s  %-12s  %s\n", "ID", "STATE", "TRIALS", "BEST",
                            "NAME");
    for (const v1::Campaign& c : resp.campaigns()) {
      out_ << absl::StrFormat(
          "%-14s  %-10s  %4u/%-4u  %-12s  %s\n", c.id(), StateOf(c.state()), c.trials(),
          c.max_trials(), c.best_trial_id().empty() ? "-" : Short(c.best_objective()), c.name());
    }
    return kExitOk;
  }

  void PrintCampaign(const v1::Campaign& c) {
    out_ << "id: " << c.id() << "\nname: " << c.name() << "\nstate: " << StateOf(c.state()) << "\n";
    if (!c.stop_reason().empty()) out_ << "stop_reason: " << c.stop_reason() << "\n";
    if (!c.error().empty()) out_ << "error: " << c.error() << "\n";
    out_ << "trials: " << c.trials() << " of at most " << c.max_trials() << " ("
         << c.failed_trials() << " penalised)\n";
    out_ << "mean_job_wall_s: " << Short(c.mean_job_wall_s()) << "\n";
    if (!c.best_trial_id().empty()) {
      out_ << "best_trial: " << c.best_trial_id()
           << "\nbest_objective: " << Exact(c.best_objective()) << "\n";
      for (const v1::ParameterValue& p : c.best())
        out_ << "  " << p.name() << " = " << Exact(p.value()) << "\n";
    }
  }

  int Show() {
    absl::StatusOr<v1::Campaign> c = GetCampaign();
    if (!c.ok()) return Report(c.status(), "campaign show");
    if (args_.json) {
      out_ << ToJson(*c);
    } else {
      PrintCampaign(*c);
    }
    return kExitOk;
  }

  int Best() {
    absl::StatusOr<v1::Campaign> c = GetCampaign();
    if (!c.ok()) return Report(c.status(), "campaign best");
    if (c->best_trial_id().empty()) {
      err_ << "bpmcal: campaign " << id_ << " has no finished trial yet\n";
      return kExitNotFound;
    }
    if (args_.json) {
      out_ << ToJson(*c);
      return kExitOk;
    }
    out_ << "trial " << c->best_trial_id() << " objective " << Exact(c->best_objective()) << "\n";
    for (const v1::ParameterValue& p : c->best())
      out_ << p.name() << " = " << Exact(p.value()) << "\n";
    return kExitOk;
  }

  int Control(const std::string& what) {
    grpc::ClientContext ctx;
    Prepare(&ctx);
    grpc::Status s;
    v1::Campaign c;
    if (what == "pause") {
      v1::PauseCampaignRequest req;
      req.set_id(id_);
      v1::PauseCampaignResponse resp;
      s = stub_->PauseCampaign(&ctx, req, &resp);
      c = resp.campaign();
    } else if (what == "resume") {
      v1::ResumeCampaignRequest req;
      req.set_id(id_);
      v1::ResumeCampaignResponse resp;
      s = stub_->ResumeCampaign(&ctx, req, &resp);
      c = resp.campaign();
    } else {
      v1::CancelCampaignRequest req;
      req.set_id(id_);
      v1::CancelCampaignResponse resp;
      s = stub_->CancelCampaign(&ctx, req, &resp);
      c = resp.campaign();
    }
    if (!s.ok()) return Report(ToAbsl(s), "campaign " + what);
    out_ << c.id() << " " << StateOf(c.state()) << "\n";
    return kExitOk;
  }

  std::string TrialLine(const v1::Trial& t) {
    std::string line =
        absl::StrFormat("%5u  %-9s  %-12s", t.seq(), TrialStateOf(t.state()), Short(t.objective()));
    for (const v1::ParameterValue& p : t.params())
      absl::StrAppend(&line, "  ", absl::StrFormat("%-12s", Short(p.value())));
    for (const v1::ExperimentScore& s : t.scores()) {
      absl::StrAppend(
          &line, "  ",
          s.penalised() ? std::string("penalised") : absl::StrFormat("%-10s", Short(s.r2())));
    }
    return line;
  }
  std::string TrialHeader(const v1::Trial& t) {
    std::string line = absl::StrFormat("%5s  %-9s  %-12s", "SEQ", "STATE", "OBJECTIVE");
    for (const v1::ParameterValue& p : t.params())
      absl::StrAppend(&line, "  ", absl::StrFormat("%-12s", p.name()));
    for (const v1::ExperimentScore& s : t.scores())
      absl::StrAppend(&line, "  ", absl::StrFormat("%-10s", "R2_" + s.experiment_id()));
    return line;
  }

  // trials.csv: seq,state,objective,<params>,r2_<experiment>... (finished trials, by seq).
  std::string TrialsCsv(const std::vector<v1::Trial>& trials) {
    std::string csv;
    bool header = false;
    for (const v1::Trial& t : trials) {
      if (t.state() == v1::TRIAL_STATE_RUNNING) continue;
      if (!header) {
        csv = "seq,state,objective";
        for (const auto& p : t.params()) absl::StrAppend(&csv, ",", p.name());
        for (const auto& s : t.scores()) absl::StrAppend(&csv, ",r2_", s.experiment_id());
        csv += "\n";
        header = true;
      }
      absl::StrAppend(&csv, t.seq(), ",", absl::AsciiStrToLower(TrialStateOf(t.state())), ",",
                      Exact(t.objective()));
      for (const auto& p : t.params()) absl::StrAppend(&csv, ",", Exact(p.value()));
      for (const auto& s : t.scores())
        absl::StrAppend(&csv, ",", std::isfinite(s.r2()) ? Exact(s.r2()) : "");
      csv += "\n";
    }
    return csv;
  }

  int Trials() {
    absl::StatusOr<std::vector<v1::Trial>> trials = GetTrials();
    if (!trials.ok()) return Report(trials.status(), "campaign trials");
    if (args_.json) {
      v1::ListTrialsResponse r;
      for (auto& t : *trials) *r.add_trials() = t;
      out_ << ToJson(r);
    } else if (!args_.Value("--csv").empty()) {
      out_ << TrialsCsv(*trials);
    } else {
      if (!trials->empty()) out_ << TrialHeader(trials->front()) << "\n";
      for (const auto& t : *trials) out_ << TrialLine(t) << "\n";
    }
    return kExitOk;
  }

  // Live table: one line per recorded trial, best so far and an ETA; re-attaches after a
  // lost stream (coordinator restart) and goes on where it was.
  int Watch() {
    uint32_t printed = 0;
    double best = INFINITY;
    bool header = false;
    v1::CampaignState last_state = v1::CAMPAIGN_STATE_UNSPECIFIED;
    auto lost_since = std::chrono::steady_clock::time_point::min();
    while (true) {
      grpc::ClientContext ctx;
      PrepareContext(&ctx, args_.token, std::chrono::hours(24 * 365));
      v1::WatchCampaignRequest req;
      req.set_id(id_);
      std::unique_ptr<grpc::ClientReader<v1::CampaignEvent>> reader =
          stub_->WatchCampaign(&ctx, req);
      v1::CampaignEvent ev;
      while (reader->Read(&ev)) {
        lost_since = std::chrono::steady_clock::time_point::min();
        double trial_wall = 0;
        int n_wall = 0;
        for (const v1::Trial& t : ev.trials()) {
          if (t.seq() <= printed) continue;
          if (!header) {
            out_ << TrialHeader(t) << "  BEST\n";
            header = true;
          }
          best = std::min(best, t.objective());
          out_ << TrialLine(t) << "  " << Short(best) << "\n";
          printed = t.seq();
          trial_wall += (t.updated_unix_ms() - t.created_unix_ms()) / 1000.0;
          ++n_wall;
        }
        const v1::Campaign& c = ev.campaign();
        if (n_wall > 0) mean_trial_s_ = trial_wall / n_wall;
        if (!Final(c.state()) && (n_wall > 0 || c.state() != last_state)) {
          last_state = c.state();
          const double left = c.max_trials() > c.trials() ? c.max_trials() - c.trials() : 0;
          err_ << "[" << StateOf(c.state()) << "] " << c.trials() << "/" << c.max_trials()
               << " trials, best " << (c.best_trial_id().empty() ? "-" : Short(c.best_objective()))
               << ", mean job " << Short(c.mean_job_wall_s()) << " s, ETA at most "
               << Short(left * mean_trial_s_) << " s\n";
        } else if (Final(c.state())) {
          out_ << "campaign " << c.id() << " " << StateOf(c.state())
               << (c.stop_reason().empty() ? "" : " (" + c.stop_reason() + ")")
               << (c.error().empty() ? "" : ": " + c.error()) << "\n";
          for (const v1::ParameterValue& p : c.best())
            out_ << "  " << p.name() << " = " << Exact(p.value()) << "\n";
          return ExitForState(c.state());
        }
      }
      grpc::Status s = reader->Finish();
      absl::Status as = ToAbsl(s);
      if (!s.ok() && ExitCodeFor(as) != kExitUnreachable) return Report(as, "campaign watch");
      const auto now = std::chrono::steady_clock::now();
      if (lost_since == std::chrono::steady_clock::time_point::min()) {
        lost_since = now;
        err_ << "coordinator unreachable, re-attaching\n";
      } else if (now - lost_since > kUnreachableBudget) {
        return Report(as, "campaign watch");
      }
      std::this_thread::sleep_for(milliseconds(500));
    }
  }

  int Export(const std::string& dir) {
    if (dir.empty()) return Usage("campaign export: --out DIR is required");
    absl::StatusOr<v1::Campaign> c = GetCampaign();
    if (!c.ok()) return Report(c.status(), "campaign export");
    absl::StatusOr<std::vector<v1::Trial>> trials = GetTrials();
    if (!trials.ok()) return Report(trials.status(), "campaign export");
    std::map<std::string, v1::SimulatedCurve> best;
    if (!c->best_trial_id().empty()) {
      v1::GetTrialRequest req;
      req.set_id(c->best_trial_id());
      v1::GetTrialResponse resp;
      grpc::ClientContext ctx;
      Prepare(&ctx);
      grpc::Status s = stub_->GetTrial(&ctx, req, &resp);
      if (!s.ok()) return Report(ToAbsl(s), "campaign export");
      for (const auto& cv : resp.trial().curves()) best[cv.experiment_id()] = cv;
    }
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    auto write = [&](const std::string& name, const std::string& text) {
      std::ofstream f(std::filesystem::path(dir) / name, std::ios::trunc);
      f << text;
      return static_cast<bool>(f.flush());
    };
    bool ok = write("trials.csv", TrialsCsv(*trials));
    for (const v1::CampaignExperiment& ce : c->spec().experiments()) {
      const v1::Experiment& x = ce.experiment();
      std::string csv = "x,mean,std\n";
      for (int k = 0; k < x.curve().x_size(); ++k) {
        absl::StrAppend(&csv, Exact(x.curve().x(k)), ",", Exact(x.curve().mean(k)), ",",
                        Exact(k < x.curve().std_size() ? x.curve().std(k) : 0.0), "\n");
      }
      ok = ok && write("experiment_" + x.id() + ".csv", csv);
      if (auto it = best.find(x.id()); it != best.end()) {
        std::string b = "x,y\n";
        for (int k = 0; k < it->second.x_size(); ++k) {
          absl::StrAppend(&b, Exact(it->second.x(k)), ",", Exact(it->second.mean(k)), "\n");
        }
        ok = ok && write("best_" + x.id() + ".csv", b);
      }
    }
    if (!ok) {
      err_ << "bpmcal: campaign export: cannot write " << dir << "\n";
      return kExitOutput;
    }
    out_ << "wrote " << dir << "/trials.csv and " << c->spec().experiments_size()
         << " experiment(s)\n";
    return kExitOk;
  }

  int Plot() {
    const std::string dir = args_.Value("--out");
    if (int rc = Export(dir); rc != kExitOk) return rc;
    std::string tool = net::EnvOr("BPMCAL_PLOT", "tools/bpmcal-plot");
    if (!std::filesystem::exists(tool)) {
      err_ << "bpmcal: campaign plot: " << tool
           << " not found (set BPMCAL_PLOT to the bpmcal-plot script); CSV files are in " << dir
           << "\n";
      return kExitInternal;
    }
    const pid_t pid = fork();
    if (pid == 0) {
      execl(tool.c_str(), tool.c_str(), "campaign", dir.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    int status = 0;
    if (pid < 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      err_ << "bpmcal: campaign plot: " << tool << " failed\n";
      return kExitInternal;
    }
    return kExitOk;
  }

  const CliArgs& args_;
  std::unique_ptr<v1::CalibrationService::Stub> stub_;
  std::ostream& out_;
  std::ostream& err_;
  std::string id_;
  double mean_trial_s_ = 0;
};

}  // namespace

int RunCampaignCommand(const CliArgs& args, std::shared_ptr<grpc::Channel> channel,
                       std::ostream& out, std::ostream& err) {
  return CampaignCli(args, std::move(channel), out, err).Run();
}

}  // namespace bpmcal::client
