#include "client/job_commands.h"

#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <thread>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "client/exit_codes.h"
#include "client/format.h"
#include "client/job_files.h"
#include "client/spec_io.h"
#include "common/formats/result_writers.h"
#include "common/net/connection.h"

namespace bpmcal::client {
namespace {

using net::ToAbsl;
using std::chrono::milliseconds;

// How long waiting keeps polling through an unreachable coordinator (it may be restarting)
// before giving up with exit code 6.
constexpr milliseconds kUnreachableBudget(60000);

// --poll-ms, default `fallback`; false (and a usage message) when malformed.
bool PollInterval(const CliContext& cli, int fallback, milliseconds* poll) {
  int ms = fallback;
  if (const std::string p = cli.args.Value("--poll-ms");
      !p.empty() && (!absl::SimpleAtoi(p, &ms) || ms < 10)) {
    cli.Usage("--poll-ms: must be an integer >= 10");
    return false;
  }
  *poll = milliseconds(ms);
  return true;
}

absl::StatusOr<std::vector<v1::Job>> ActiveJobs(const CliContext& cli) {
  std::vector<v1::Job> jobs;
  for (v1::JobState state : {v1::JOB_STATE_LEASED, v1::JOB_STATE_QUEUED}) {
    v1::ListJobsRequest request;
    request.set_state(state);
    request.set_limit(10000);
    v1::ListJobsResponse response;
    grpc::ClientContext context;
    cli.Prepare(&context);
    grpc::Status s = cli.stub->ListJobs(&context, request, &response);
    if (!s.ok()) return ToAbsl(s);
    jobs.insert(jobs.end(), response.jobs().begin(), response.jobs().end());
  }
  return jobs;
}

// What a plain (non-terminal) watch prints a line for: a change of state or progress decile.
std::string ChangeKey(const v1::Job& j) {
  return absl::StrCat(j.state(), ":", static_cast<int>(j.progress().fraction() * 10));
}

int WatchAll(const CliContext& cli, milliseconds poll) {
  std::map<std::string, std::string> last_key;  // job id -> ChangeKey at the last poll
  int drawn_lines = 0;                          // terminal: lines of the last redraw
  for (;;) {
    auto jobs = ActiveJobs(cli);
    if (!jobs.ok()) return cli.Report(jobs.status(), "watch");
    std::set<std::string> active;
    for (const v1::Job& j : *jobs) active.insert(j.id());
    // Jobs that left the active set since the last poll: show how they ended.
    std::string finished;
    for (auto it = last_key.begin(); it != last_key.end();) {
      if (active.count(it->first) > 0) {
        ++it;
        continue;
      }
      if (auto job = cli.GetJob(it->first); job.ok()) {
        absl::StrAppend(&finished, WatchLine(*job), "\n");
      }
      it = last_key.erase(it);
    }
    if (cli.tty) {
      if (drawn_lines > 0) cli.err << "\033[" << drawn_lines << "A\r\033[J";
      const std::string table = WatchTable(*jobs);
      cli.err << finished << table << std::flush;
      drawn_lines = static_cast<int>(std::count(table.begin(), table.end(), '\n'));
    } else {
      cli.err << finished;
      for (const v1::Job& j : *jobs) {
        auto it = last_key.find(j.id());
        if (it == last_key.end() || it->second != ChangeKey(j)) cli.err << WatchLine(j) << "\n";
      }
    }
    for (const v1::Job& j : *jobs) last_key[j.id()] = ChangeKey(j);
    if (jobs->empty()) {
      cli.err << "no queued or running jobs\n";
      return kExitOk;
    }
    std::this_thread::sleep_for(poll);
  }
}

}  // namespace

absl::StatusOr<v1::Job> WaitForJob(const CliContext& cli, const std::string& id,
                                   milliseconds poll) {
  auto unreachable_since = std::chrono::steady_clock::time_point::min();
  v1::JobState last_state = v1::JOB_STATE_UNSPECIFIED;
  int last_decile = -1;
  for (;;) {
    auto job = cli.GetJob(id);
    if (!job.ok()) {
      if (ExitCodeFor(job.status()) != kExitUnreachable) return job.status();
      const auto now = std::chrono::steady_clock::now();
      if (unreachable_since == std::chrono::steady_clock::time_point::min()) {
        unreachable_since = now;
        cli.err << (cli.tty ? "\n" : "")
                << "coordinator unreachable, retrying: " << job.status().message() << "\n";
      } else if (now - unreachable_since > kUnreachableBudget) {
        return job.status();
      }
    } else {
      unreachable_since = std::chrono::steady_clock::time_point::min();
      // A job too short for a heartbeat never reported progress: show a success as done.
      if (job->state() == v1::JOB_STATE_SUCCEEDED) job->mutable_progress()->set_fraction(1.0);
      const int decile = static_cast<int>(job->progress().fraction() * 10);
      if (cli.tty) {
        cli.err << "\r" << ProgressLine(*job, 30) << "\033[K" << std::flush;
      } else if (job->state() != last_state || decile != last_decile) {
        cli.err << ProgressLine(*job, 20) << "\n";
      }
      last_state = job->state();
      last_decile = decile;
      if (IsTerminal(job->state())) {
        if (cli.tty) cli.err << "\n";
        return job;
      }
    }
    std::this_thread::sleep_for(poll);
  }
}

int WatchCommand(const CliContext& cli) {
  if (cli.args.positional.size() > 1) return cli.Usage("watch: takes at most one job ID");
  milliseconds poll;
  if (!PollInterval(cli, 1000, &poll)) return kExitUsage;
  if (cli.args.positional.empty()) return WatchAll(cli, poll);
  const std::string& id = cli.args.positional[0];
  auto job = WaitForJob(cli, id, poll);
  if (!job.ok()) return cli.Report(job.status(), "watch " + id);
  if (cli.args.json) {
    v1::GetJobResponse r;
    *r.mutable_job() = *job;
    cli.out << ToJson(r);
  } else {
    cli.out << id << " " << StateName(job->state()) << "\n";
  }
  return ReportFinalState(cli, *job);
}

int FetchCommand(const CliContext& cli) {
  if (cli.args.positional.size() != 1) return cli.Usage("fetch: needs exactly one job ID");
  const std::string& id = cli.args.positional[0];
  const std::string out_dir = cli.args.Value("--out");
  if (out_dir.empty()) return cli.Usage("fetch: --out DIR is required");
  if (absl::Status o = CheckOutputFolder(out_dir, cli.args.overwrite); !o.ok()) {
    cli.err << "bpmcal: --out " << out_dir << ": " << o.message()
            << (absl::IsFailedPrecondition(o) ? " (use --overwrite to replace it)" : "") << "\n";
    return kExitOutput;
  }
  auto response = cli.GetJobResult(id);
  if (!response.ok()) return cli.Report(response.status(), "fetch " + id);
  const v1::Job& job = response->job();
  if (!IsTerminal(job.state())) {
    cli.err << "bpmcal: job " << id << " is " << StateName(job.state())
            << ": nothing to fetch yet (bpmcal watch " << id << " waits for it)\n";
    return kExitNotFinished;
  }
  if (job.state() != v1::JOB_STATE_SUCCEEDED) {
    const int code = ReportFinalState(cli, job);
    cli.err << "bpmcal: no result to fetch\n";
    return code;
  }
  const v1::SimulationSpec* spec = response->has_spec() ? &response->spec() : nullptr;
  std::optional<VtkSeriesFiles> vtk;
  if (cli.args.vtk) {
    if (spec != nullptr && !(spec->scenario().outputs().vtk_interval_s() > 0.0)) {
      cli.err << "bpmcal: fetch --vtk: job " << id
              << " has no VTK snapshots: its spec has scenario.outputs.vtk_interval_s = 0. "
                 "Submit it again with an interval, or fetch without --vtk and run: bpmcal-sim "
                 "run "
              << out_dir << "/spec.json --out VTKDIR --vtk-interval SECONDS (same bits)\n";
      return kExitNotFound;
    }
    absl::StatusOr<VtkSeriesFiles> files = FetchJobVtk(cli, id);
    if (!files.ok()) return cli.Report(files.status(), "fetch --vtk " + id);
    vtk = std::move(*files);
  }
  if (absl::Status w = WriteResultFolder(response->result(), spec, out_dir, cli.args.overwrite,
                                         vtk ? &vtk->files : nullptr);
      !w.ok()) {
    cli.err << "bpmcal: writing " << out_dir << ": " << w.message() << "\n";
    return kExitOutput;
  }
  if (cli.args.json) {
    cli.out << ToJson(job);
  } else {
    cli.out << id << ": " << ResultSummaryLine(response->result()) << "; wrote " << out_dir
            << "/{curve.csv,bond_stats.csv,summary.json" << (spec ? ",spec.json" : "") << "}\n";
    if (vtk) {
      cli.out << id << ": wrote " << out_dir
              << "/vtk/{particles,bonds,walls}.pvd: " << vtk->snapshots << " snapshots, model time "
              << FormatDouble(vtk->first_time_s) << " to " << FormatDouble(vtk->last_time_s)
              << " s\n";
    }
  }
  return kExitOk;
}

}  // namespace bpmcal::client
