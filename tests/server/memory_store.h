// An in-memory JobStore + ReadStore for queue and handler tests: applies each batch
// synchronously (atomically: a failing batch changes nothing) and can be told to fail the next
// write.
#pragma once

#include <map>
#include <mutex>

#include "absl/strings/str_cat.h"
#include "server/store/job_store.h"
#include "server/store/read_store.h"

namespace bpmcal::server::testing {

class MemoryStore final : public JobStore, public ReadStore {
 public:
  std::shared_future<absl::Status> Submit(WriteBatch batch) override {
    std::promise<absl::Status> p;
    std::lock_guard<std::mutex> lock(mu_);
    ++batches_;
    if (fail_next_) {
      fail_next_ = false;
      p.set_value(absl::InternalError("injected write failure"));
      return p.get_future().share();
    }
    State copy = state_;
    absl::Status s;
    for (const Mutation& m : batch.mutations) {
      s = std::visit([&](const auto& x) { return Apply(copy, x); }, m);
      if (!s.ok()) break;
    }
    if (s.ok()) state_ = std::move(copy);
    p.set_value(s);
    return p.get_future().share();
  }

  absl::StatusOr<std::vector<JobRecord>> LoadActiveJobs() override {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<JobRecord> out;
    for (const auto& [seq, id] : state_.by_seq) {
      const JobRecord& j = state_.jobs.at(id);
      if (j.state == v1::JOB_STATE_QUEUED || j.state == v1::JOB_STATE_LEASED) out.push_back(j);
    }
    return out;
  }
  absl::StatusOr<std::vector<WorkerRecord>> LoadWorkers() override {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<WorkerRecord> out;
    for (const auto& [id, w] : state_.workers) out.push_back(w);
    return out;
  }
  absl::StatusOr<int64_t> MaxJobSeq() override {
    std::lock_guard<std::mutex> lock(mu_);
    return state_.by_seq.empty() ? 0 : state_.by_seq.rbegin()->first;
  }
  absl::StatusOr<std::optional<JobRecord>> FindJob(const std::string& id) override {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = state_.jobs.find(id);
    if (it == state_.jobs.end()) return std::optional<JobRecord>();
    return std::optional<JobRecord>(it->second);
  }
  absl::StatusOr<std::optional<JobRecord>> FindJobByIdempotencyKey(
      const std::string& key) override {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& [id, j] : state_.jobs) {
      if (j.idempotency_key == key) return std::optional<JobRecord>(j);
    }
    return std::optional<JobRecord>();
  }
  absl::StatusOr<std::string> LoadSpec(const std::string& id) override {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = state_.specs.find(id);
    if (it == state_.specs.end()) return absl::NotFoundError(id);
    return it->second;
  }

  // ---- ReadStore ----
  absl::StatusOr<std::vector<JobRecord>> ListJobs(const JobFilter& filter) override {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<JobRecord> out;
    for (auto it = state_.by_seq.rbegin(); it != state_.by_seq.rend(); ++it) {
      if (out.size() >= filter.limit) break;
      const JobRecord& j = state_.jobs.at(it->second);
      if (filter.state != v1::JOB_STATE_UNSPECIFIED && j.state != filter.state) continue;
      if (!filter.campaign_id.empty() && j.campaign_id != filter.campaign_id) continue;
      out.push_back(j);
    }
    return out;
  }
  absl::StatusOr<StoredResult> GetResult(const std::string& job_id) override {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = state_.result_blobs.find(job_id);
    if (it == state_.result_blobs.end()) return absl::NotFoundError(job_id);
    return it->second;
  }
  absl::StatusOr<std::optional<Artifact>> GetArtifact(const std::string& sha256) override {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = state_.artifacts.find(sha256);
    if (it == state_.artifacts.end()) return std::optional<Artifact>();
    return std::optional<Artifact>(it->second);
  }

  // ---- test inspection ----
  void FailNextWrite() {
    std::lock_guard<std::mutex> lock(mu_);
    fail_next_ = true;
  }
  JobRecord Job(const std::string& id) {
    std::lock_guard<std::mutex> lock(mu_);
    return state_.jobs.at(id);
  }
  int ResultCount(const std::string& job_id) {
    std::lock_guard<std::mutex> lock(mu_);
    return static_cast<int>(state_.results.count(job_id));
  }
  int EventCount(const std::string& kind) {
    std::lock_guard<std::mutex> lock(mu_);
    int n = 0;
    for (const AppendEvent& e : state_.events) n += e.kind == kind;
    return n;
  }

 private:
  struct State {
    std::map<std::string, JobRecord> jobs;
    std::map<int64_t, std::string> by_seq;
    std::map<std::string, std::string> specs;
    std::multimap<std::string, std::string> results;   // job id -> lease id
    std::map<std::string, StoredResult> result_blobs;  // job id -> what GetResult returns
    std::map<std::string, Artifact> artifacts;         // sha256 -> artifact
    std::map<std::string, WorkerRecord> workers;
    std::vector<AppendEvent> events;
  };

  static absl::Status Apply(State& s, const InsertJob& m) {
    if (s.jobs.count(m.job.id)) return absl::AlreadyExistsError(m.job.id);
    s.jobs[m.job.id] = m.job;
    s.by_seq[m.job.seq] = m.job.id;
    s.specs[m.job.id] = m.spec_blob;
    return absl::OkStatus();
  }
  static absl::Status Apply(State& s, const UpdateJob& m) {
    if (!s.jobs.count(m.job.id)) return absl::NotFoundError(m.job.id);
    s.jobs[m.job.id] = m.job;
    return absl::OkStatus();
  }
  static absl::Status Apply(State& s, const InsertResult& m) {
    // The real schema has results.job_id UNIQUE; a second insert is an error.
    if (s.results.count(m.job_id)) return absl::AlreadyExistsError(m.job_id);
    s.results.insert({m.job_id, m.lease_id});
    s.result_blobs[m.job_id] = StoredResult{m.lease_id, m.result_blob};
    return absl::OkStatus();
  }
  static absl::Status Apply(State& s, const UpsertWorker& m) {
    s.workers[m.worker.id] = m.worker;
    return absl::OkStatus();
  }
  static absl::Status Apply(State& s, const AppendEvent& m) {
    s.events.push_back(m);
    return absl::OkStatus();
  }
  static absl::Status Apply(State& s, const InsertArtifact& m) {
    s.artifacts.emplace(m.sha256, Artifact{m.kind, m.bytes ? *m.bytes : std::string()});
    return absl::OkStatus();  // content-addressed: a second insert of the same hash is a no-op
  }
  static absl::Status Apply(State&, const SqlMutation&) {
    return absl::UnimplementedError("MemoryStore runs no SQL");
  }

  std::mutex mu_;
  State state_;
  bool fail_next_ = false;
  int batches_ = 0;
};

}  // namespace bpmcal::server::testing
