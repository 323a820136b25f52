#include "client/format.h"

#include <algorithm>
#include <ctime>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "google/protobuf/util/json_util.h"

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
  std::string name = v1::JobState_Name(state);
  const std::string prefix = "JOB_STATE_";
  if (name.rfind(prefix, 0) == 0) name = name.substr(prefix.size());
  return name.empty() ? absl::StrCat(static_cast<int>(state)) : name;
}

bool ParseState(const std::string& text, v1::JobState* state) {
  std::string upper = absl::AsciiStrToUpper(text);
  if (upper.rfind("JOB_STATE_", 0) != 0) upper = "JOB_STATE_" + upper;
  return v1::JobState_Parse(upper, state) && *state != v1::JOB_STATE_UNSPECIFIED;
}

std::string ProgressLine(const v1::Job& job, int bar_width) {
  const double f = std::clamp(job.progress().fraction(), 0.0, 1.0);
  const int filled = static_cast<int>(f * bar_width + 1e-9);
  std::string bar = absl::StrCat("[", std::string(filled, '#'),
                                 std::string(bar_width - filled, '-'), "]");
  std::string line = absl::StrFormat("%s %5.1f%% %s", bar, 100.0 * f, StateName(job.state()));
  if (job.progress().model_time_s() > 0) {
    absl::StrAppendFormat(&line, " t=%.3e s", job.progress().model_time_s());
  }
  if (job.progress().steps_per_s() > 0) {
    absl::StrAppendFormat(&line, " %.1e steps/s", job.progress().steps_per_s());
  }
  return line;
}

std::string JobsTable(const v1::ListJobsResponse& jobs) {
  std::string out = absl::StrFormat("%-36s  %-9s  %-20s  %-8s  %-6s  %-20s  %s\n", "ID", "STATE",
                                    "NAME", "ATTEMPTS", "DONE", "WORKER", "UPDATED");
  for (const v1::Job& j : jobs.jobs()) {
    absl::StrAppendFormat(&out, "%-36s  %-9s  %-20s  %-8s  %5.1f%%  %-20s  %s\n", j.id(),
                          StateName(j.state()), OrDash(j.name()),
                          absl::StrCat(j.attempts(), "/", j.max_attempts()),
                          100.0 * std::clamp(j.progress().fraction(), 0.0, 1.0),
                          OrDash(j.worker_id()), FormatTime(j.updated_unix_ms()));
  }
  return out;
}

std::string WorkersTable(const v1::ListWorkersResponse& workers) {
  std::string out = absl::StrFormat("%-24s  %-5s  %-7s  %-28s  %-5s  %-20s  %s\n", "ID", "ALIVE",
                                    "BACKEND", "DEVICE", "BATCH", "LAST SEEN", "JOBS");
  for (const v1::WorkerInfo& w : workers.workers()) {
    std::string backend = v1::Backend_Name(w.capabilities().backend());
    if (backend.rfind("BACKEND_", 0) == 0) backend = absl::AsciiStrToLower(backend.substr(8));
    absl::StrAppendFormat(&out, "%-24s  %-5s  %-7s  %-28s  %-5d  %-20s  %d\n", w.id(),
                          w.alive() ? "yes" : "no", backend, OrDash(w.capabilities().device_name()),
                          w.capabilities().max_batch(), FormatTime(w.last_seen_unix_ms()),
                          w.job_ids_size());
  }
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

std::string ToJson(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  std::string json;
  const auto status = google::protobuf::util::MessageToJsonString(message, &json, options);
  if (!status.ok()) return absl::StrCat("{\"error\": \"", status.ToString(), "\"}\n");
  if (json.empty() || json.back() != '\n') json.push_back('\n');
  return json;
}

}  // namespace bpmcal::client
