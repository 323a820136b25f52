#include "client/format.h"

#include <algorithm>
#include <ctime>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/base/progress_bar.h"

namespace bpmcal::client {
namespace {

std::string FormatTime(int64_t unix_ms) {
  if (unix_ms <= 0) return "-";
  const std::time_t t = static_cast<std::time_t>(unix_ms / 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string OrDash(const std::string& s) { return s.empty() ? "-" : s; }

}  // namespace

std::string StateName(v1::JobState state) {
  // LEASED is the queue's word; for users a job with a live lease is running.
  if (state == v1::JOB_STATE_LEASED) return "RUNNING";
  std::string name = v1::JobState_Name(state);
  const std::string prefix = "JOB_STATE_";
  if (name.rfind(prefix, 0) == 0) name = name.substr(prefix.size());
  return name.empty() ? absl::StrCat(static_cast<int>(state)) : name;
}

bool ParseState(const std::string& text, v1::JobState* state) {
  std::string upper = absl::AsciiStrToUpper(text);
  if (upper == "RUNNING") upper = "LEASED";
  if (upper.rfind("JOB_STATE_", 0) != 0) upper = "JOB_STATE_" + upper;
  return v1::JobState_Parse(upper, state) && *state != v1::JOB_STATE_UNSPECIFIED;
}

std::string ProgressLine(const v1::Job& job, int bar_width) {
  const double f = std::clamp(job.progress().fraction(), 0.0, 1.0);
  std::string line = absl::StrFormat("%s %5.1f%% %s", ProgressBar(f, bar_width), 100.0 * f,
                                     StateName(job.state()));
  if (job.progress().model_time_s() > 0) {
    absl::StrAppendFormat(&line, " t=%.3e s", job.progress().model_time_s());
  }
  if (job.progress().steps_per_s() > 0) {
    absl::StrAppendFormat(&line, " %.1e steps/s", job.progress().steps_per_s());
  }
  return line;
}

namespace {

// Width of a column: the longest of its header and values.
template <class Rows, class Get>
int Width(const char* header, const Rows& rows, Get get) {
  size_t w = std::string(header).size();
  for (const auto& row : rows) w = std::max(w, get(row).size());
  return static_cast<int>(w);
}

std::string Done(const v1::Job& j) {
  const double f = j.state() == v1::JOB_STATE_SUCCEEDED ? 1.0 : j.progress().fraction();
  return absl::StrFormat("%.1f%%", 100.0 * std::clamp(f, 0.0, 1.0));
}

}  // namespace

std::string JobsTable(const v1::ListJobsResponse& jobs) {
  // Columns as wide as their contents (ids are "job-000001"), so the table fits a terminal.
  const auto& rows = jobs.jobs();
  const int id_w = Width("ID", rows, [](const v1::Job& j) { return j.id(); });
  const int name_w = Width("NAME", rows, [](const v1::Job& j) { return OrDash(j.name()); });
  const int worker_w =
      Width("WORKER", rows, [](const v1::Job& j) { return OrDash(j.worker_id()); });
  std::string out =
      absl::StrFormat("%-*s  %-9s  %-*s  %-8s  %6s  %-*s  %s\n", id_w, "ID", "STATE", name_w,
                      "NAME", "ATTEMPTS", "DONE", worker_w, "WORKER", "UPDATED");
  for (const v1::Job& j : rows) {
    absl::StrAppendFormat(&out, "%-*s  %-9s  %-*s  %-8s  %6s  %-*s  %s\n", id_w, j.id(),
                          StateName(j.state()), name_w, OrDash(j.name()),
                          absl::StrCat(j.attempts(), "/", j.max_attempts()), Done(j), worker_w,
                          OrDash(j.worker_id()), FormatTime(j.updated_unix_ms()));
  }
  return out;
}

std::string WatchLine(const v1::Job& j) {
  v1::Job shown = j;
  if (j.state() == v1::JOB_STATE_SUCCEEDED) shown.mutable_progress()->set_fraction(1.0);
  return absl::StrCat(j.id(), "  ", OrDash(j.name()), "  ", ProgressLine(shown, 20),
                      j.worker_id().empty() ? "" : absl::StrCat("  on ", j.worker_id()));
}

std::string WatchTable(const std::vector<v1::Job>& jobs) {
  std::string out;
  for (const v1::Job& j : jobs) absl::StrAppend(&out, WatchLine(j), "\n");
  return out;
}

std::string WorkersTable(const v1::ListWorkersResponse& workers) {
  const auto& rows = workers.workers();
  const int id_w = Width("ID", rows, [](const v1::WorkerInfo& w) { return w.id(); });
  const int dev_w = Width("DEVICE", rows, [](const v1::WorkerInfo& w) {
    return OrDash(w.capabilities().device_name());
  });
  std::string out =
      absl::StrFormat("%-*s  %-7s  %-7s  %-*s  %-5s  %-20s  %s\n", id_w, "ID", "STATUS", "BACKEND",
                      dev_w, "DEVICE", "BATCH", "LAST SEEN", "JOBS");
  for (const v1::WorkerInfo& w : rows) {
    // "stopped": the worker said goodbye on a clean exit; "lost": it went silent.
    const std::string status = w.alive() ? "alive" : (w.stopped() ? "stopped" : "lost");
    absl::StrAppendFormat(
        &out, "%-*s  %-7s  %-7s  %-*s  %-5d  %-20s  %d\n", id_w, w.id(), status,
        EnumWord(*v1::Backend_descriptor()->FindValueByNumber(w.capabilities().backend())), dev_w,
        OrDash(w.capabilities().device_name()), w.capabilities().max_batch(),
        FormatTime(w.last_seen_unix_ms()), w.job_ids_size());
  }
  return out;
}

double PeakPistonForce(const v1::SimulationResult& r) {
  double peak = 0.0;
  for (const v1::CurvePoint& p : r.curve()) peak = std::max(peak, p.piston_force_n());
  return peak;
}

std::string ResultSummaryLine(const v1::SimulationResult& r) {
  const v1::RunFacts& f = r.facts();
  std::string line =
      absl::StrFormat("stop %s after %d steps, %.3g s model time, %.3g s wall time",
                      EnumWord(*v1::StopReason_descriptor()->FindValueByNumber(f.stop_reason())),
                      f.steps(), f.model_time_s(), f.wall_time_s());
  if (r.curve_size() > 0)
    absl::StrAppendFormat(&line, ", peak piston force %.4g N", PeakPistonForce(r));
  return line;
}

std::string ResultDetail(const v1::SimulationResult& r) {
  const v1::RunFacts& f = r.facts();
  std::string out;
  absl::StrAppend(&out, "stop:      ",
                  EnumWord(*v1::StopReason_descriptor()->FindValueByNumber(f.stop_reason())), "\n");
  absl::StrAppendFormat(&out, "steps:     %d (dt %.4g s, model time %.6g s)\n", f.steps(),
                        f.time_step_s(), f.model_time_s());
  absl::StrAppendFormat(&out, "wall time: %.3g s (%.0f steps/s, %s)\n", f.wall_time_s(),
                        f.steps_per_s(), OrDash(f.device()));
  if (r.curve_size() > 0) {
    absl::StrAppendFormat(&out, "peak force: %.6g N (piston)\n", PeakPistonForce(r));
  }
  absl::StrAppend(&out, "curve:     ", r.curve_size(), " points, ", r.bond_stats_size(),
                  " bond-statistics samples\n");
  return out;
}

std::string JobDetail(const v1::Job& j) {
  std::string out;
  absl::StrAppend(&out, "id:        ", j.id(), "\n");
  absl::StrAppend(&out, "name:      ", OrDash(j.name()), "\n");
  absl::StrAppend(&out, "state:     ", StateName(j.state()),
                  j.cancel_requested() ? " (cancel requested)" : "", "\n");
  absl::StrAppend(&out, "attempts:  ", j.attempts(), "/", j.max_attempts(), "\n");
  absl::StrAppend(&out, "worker:    ", OrDash(j.worker_id()), "\n");
  absl::StrAppend(&out, "progress:  ", ProgressLine(j, 20), "\n");
  absl::StrAppend(&out, "created:   ", FormatTime(j.created_unix_ms()), "\n");
  absl::StrAppend(&out, "updated:   ", FormatTime(j.updated_unix_ms()), "\n");
  if (j.state() == v1::JOB_STATE_LEASED) {
    absl::StrAppend(&out, "lease end: ", FormatTime(j.lease_expires_unix_ms()), "\n");
  }
  if (!j.campaign_id().empty()) absl::StrAppend(&out, "campaign:  ", j.campaign_id(), "\n");
  if (!j.error().empty()) absl::StrAppend(&out, "error:     ", j.error(), "\n");
  return out;
}

}  // namespace bpmcal::client
