#include "server/http/pool_json.h"

#include "google/protobuf/util/json_util.h"
#include "server/http/campaign_json.h"
#include "server/http/json_writer.h"

namespace bpmcal::server::http {
namespace {

// The CLI's words: a job with a live lease is "running" (docs/service.md "Tables").
std::string JobStateWord(v1::JobState s) {
  if (s == v1::JOB_STATE_LEASED) return "running";
  return EnumWord(v1::JobState_Name(s), "JOB_STATE_");
}

absl::StatusOr<int64_t> FinishedSince(ReadStore& store, v1::JobState state, int64_t since_ms) {
  JobFilter f;
  f.state = state;
  f.limit = 10000;  // newest first; a pool finishing more than 160 jobs/s is undercounted
  absl::StatusOr<std::vector<JobRecord>> jobs = store.ListJobs(f);
  if (!jobs.ok()) return jobs.status();
  int64_t n = 0;
  for (const JobRecord& j : *jobs) n += j.updated_ms >= since_ms ? 1 : 0;
  return n;
}

}  // namespace

absl::StatusOr<std::string> PoolJson(JobQueue& queue, ReadStore& store, int64_t now_ms) {
  const std::vector<WorkerView> workers = queue.ListWorkers();
  const QueueStats stats = queue.GetStats();
  int64_t finished = 0;
  for (v1::JobState s : {v1::JOB_STATE_SUCCEEDED, v1::JOB_STATE_FAILED}) {
    absl::StatusOr<int64_t> n = FinishedSince(store, s, now_ms - kRateWindowMs);
    if (!n.ok()) return n.status();
    finished += *n;
  }
  JsonWriter w;
  w.BeginObject();
  w.FieldInt("now_ms", now_ms);
  w.Key("workers");
  w.BeginArray();
  for (const WorkerView& v : workers) {
    const v1::Capabilities& caps = v.worker.capabilities;
    w.BeginObject();
    w.Field("id", v.worker.id);
    w.Field("hostname", v.worker.hostname);
    w.Field("backend", EnumWord(v1::Backend_Name(caps.backend()), "BACKEND_"));
    w.Field("device", caps.device_name());
    w.FieldInt("device_memory_bytes", static_cast<int64_t>(caps.device_memory_bytes()));
    w.FieldInt("threads", caps.threads());
    w.FieldInt("max_batch", caps.max_batch());
    w.Field("version", caps.version());
    w.Field("status", v.alive ? "alive" : (v.stopped ? "stopped" : "lost"));
    w.FieldInt("last_seen_ms", v.worker.last_seen_ms);
    w.Key("jobs");
    w.BeginArray();
    for (const std::string& id : v.job_ids) {
      absl::StatusOr<std::optional<JobRecord>> j = store.FindJob(id);
      if (!j.ok()) return j.status();
      w.BeginObject();
      w.Field("id", id);
      w.Field("name", j->has_value() ? (*j)->name : "");
      w.FieldNumber("fraction", j->has_value() ? (*j)->progress.fraction() : 0.0);
      w.FieldNumber("steps_per_s", j->has_value() ? (*j)->progress.steps_per_s() : 0.0);
      w.EndObject();
    }
    w.EndArray();
    w.EndObject();
  }
  w.EndArray();
  w.Key("queue");
  w.BeginObject();
  w.FieldInt("queued", stats.queued);
  w.FieldInt("leased", stats.leased);
  w.FieldInt("submitted", static_cast<int64_t>(stats.submitted));
  w.FieldInt("started", static_cast<int64_t>(stats.started));
  w.FieldInt("succeeded", static_cast<int64_t>(stats.succeeded));
  w.FieldInt("failed", static_cast<int64_t>(stats.failed));
  w.FieldInt("cancelled", static_cast<int64_t>(stats.cancelled));
  w.FieldInt("requeued", static_cast<int64_t>(stats.requeued));
  w.FieldInt("leases_expired", static_cast<int64_t>(stats.leases_expired));
  w.EndObject();
  w.FieldInt("workers_alive", stats.workers_alive);
  w.FieldNumber("jobs_per_s", double(finished) / (kRateWindowMs / 1000.0));
  w.EndObject();
  return w.str();
}

absl::StatusOr<std::string> JobJson(ReadStore& store, const std::string& id) {
  absl::StatusOr<std::optional<JobRecord>> found = store.FindJob(id);
  if (!found.ok()) return found.status();
  if (!found->has_value()) return absl::NotFoundError("job '" + id + "' not found");
  const JobRecord& j = **found;
  JsonWriter w;
  w.BeginObject();
  w.Key("job");
  w.BeginObject();
  w.Field("id", j.id);
  w.Field("name", j.name);
  w.Field("state", JobStateWord(j.state));
  w.Field("campaign_id", j.campaign_id);
  w.FieldInt("attempts", j.attempts);
  w.FieldInt("max_attempts", j.max_attempts);
  w.Field("worker_id", j.worker_id);
  w.Field("error", j.error);
  w.FieldNumber("fraction", j.progress.fraction());
  w.FieldInt("created_ms", j.created_ms);
  w.FieldInt("updated_ms", j.updated_ms);
  w.EndObject();
  w.Key("result");
  if (j.state != v1::JOB_STATE_SUCCEEDED) {
    w.Null();
    w.EndObject();
    return w.str();
  }
  absl::StatusOr<StoredResult> stored = store.GetResult(id);
  if (!stored.ok()) return stored.status();
  v1::SimulationResult r;
  if (!r.ParseFromString(stored->result_blob)) {
    return absl::InternalError("job '" + id + "': stored result does not parse");
  }
  w.BeginObject();
  w.Key("curve");
  w.BeginObject();
  struct Column {
    const char* name;
    double (v1::CurvePoint::*get)() const;
  };
  for (const Column& c : {Column{"time_s", &v1::CurvePoint::time_s},
                          Column{"displacement_m", &v1::CurvePoint::displacement_m},
                          Column{"piston_force_n", &v1::CurvePoint::piston_force_n},
                          Column{"strain", &v1::CurvePoint::strain},
                          Column{"stress_pa", &v1::CurvePoint::stress_pa}}) {
    w.Key(c.name);
    w.BeginArray();
    for (const v1::CurvePoint& p : r.curve()) w.Number((p.*c.get)());
    w.EndArray();
  }
  w.EndObject();
  w.Key("bond_stats");
  w.BeginObject();
  w.Key("displacement_m");
  w.BeginArray();
  for (const v1::BondStatsSample& b : r.bond_stats()) w.Number(b.displacement_m());
  w.EndArray();
  struct Count {
    const char* name;
    uint32_t (v1::BondStatsSample::*get)() const;
  };
  for (const Count& c :
       {Count{"intact", &v1::BondStatsSample::intact},
        Count{"quasi_broken_compression", &v1::BondStatsSample::quasi_broken_compression},
        Count{"quasi_broken_tension", &v1::BondStatsSample::quasi_broken_tension},
        Count{"removed", &v1::BondStatsSample::removed}}) {
    w.Key(c.name);
    w.BeginArray();
    for (const v1::BondStatsSample& b : r.bond_stats()) w.Int((b.*c.get)());
    w.EndArray();
  }
  w.EndObject();
  std::string facts;
  google::protobuf::util::JsonPrintOptions opts;
  opts.preserve_proto_field_names = true;
  if (!google::protobuf::util::MessageToJsonString(r.facts(), &facts, opts).ok()) facts = "{}";
  w.Key("facts");
  w.Raw(facts);
  w.EndObject();
  w.EndObject();
  return w.str();
}

}  // namespace bpmcal::server::http
