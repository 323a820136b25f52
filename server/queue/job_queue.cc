#include "server/queue/job_queue.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "spdlog/spdlog.h"

namespace bpmcal::server {
namespace {

// A poison job must not loop forever, nor may a client ask for unbounded retries.
constexpr uint32_t kMaxMaxAttempts = 100;
// Larger specs (big explicit scenes) are read back from the store when leased.
constexpr size_t kMaxCachedSpecBytes = 1 << 20;

// "<job id>/<hex>" -> "<job id>"; "" when malformed.
std::string JobIdOfLease(const std::string& lease_id) {
  const size_t slash = lease_id.rfind('/');
  return slash == std::string::npos || slash == 0 ? std::string() : lease_id.substr(0, slash);
}

AppendEvent Event(int64_t now, std::string kind, const JobRecord& job, std::string message = "") {
  return AppendEvent{now, std::move(kind), job.id, job.worker_id, job.lease_id, std::move(message)};
}

bool IsLive(v1::JobState s) { return s == v1::JOB_STATE_QUEUED || s == v1::JOB_STATE_LEASED; }

// True when `job` is leased to `worker_id` under `lease_id`: the only caller whose heartbeat,
// completion or failure counts. Anything else is a late or duplicate call.
bool HoldsLease(const JobRecord& job, const std::string& lease_id, const std::string& worker_id) {
  return job.state == v1::JOB_STATE_LEASED && job.lease_id == lease_id &&
         job.worker_id == worker_id;
}

}  // namespace

absl::StatusOr<std::unique_ptr<JobQueue>> JobQueue::Create(JobStore* store, const Clock* clock,
                                                           QueueOptions options) {
  std::unique_ptr<JobQueue> q(new JobQueue(store, clock, options));
  absl::StatusOr<std::vector<JobRecord>> jobs = store->LoadActiveJobs();
  if (!jobs.ok()) return jobs.status();
  absl::StatusOr<int64_t> max_seq = store->MaxJobSeq();
  if (!max_seq.ok()) return max_seq.status();
  absl::StatusOr<std::vector<WorkerRecord>> workers = store->LoadWorkers();
  if (!workers.ok()) return workers.status();
  std::lock_guard<std::mutex> lock(q->mu_);
  for (const JobRecord& j : *jobs) q->PutLiveLocked(j);
  q->next_seq_ = *max_seq + 1;
  for (WorkerRecord& w : *workers) q->workers_[w.id].record = std::move(w);
  spdlog::info("event=queue_loaded live_jobs={} workers={} next_seq={}", jobs->size(),
               workers->size(), q->next_seq_);
  return q;
}

JobQueue::JobQueue(JobStore* store, const Clock* clock, QueueOptions options)
    : store_(store), clock_(clock), options_(options), rng_(std::random_device{}()) {}

JobQueue::~JobQueue() { Shutdown(); }

void JobQueue::PutLiveLocked(const JobRecord& job) {
  EraseLiveLocked(job.id);
  live_[job.id] = job;
  if (!job.idempotency_key.empty()) keys_[job.idempotency_key] = job.id;
  if (job.state == v1::JOB_STATE_QUEUED) queued_[job.seq] = job.id;
  if (job.state == v1::JOB_STATE_LEASED) expiry_.insert({job.lease_expires_ms, job.id});
}

void JobQueue::EraseLiveLocked(const std::string& job_id) {
  auto it = live_.find(job_id);
  if (it == live_.end()) return;
  queued_.erase(it->second.seq);
  expiry_.erase({it->second.lease_expires_ms, job_id});
  specs_.erase(job_id);
  live_.erase(it);
}

void JobQueue::LeaveLeasedLocked(JobRecord& job) {
  expiry_.erase({job.lease_expires_ms, job.id});
  job.lease_expires_ms = 0;
}

void JobQueue::FinishLocked(JobRecord& job, v1::JobState state, int64_t now, WriteBatch& batch) {
  LeaveLeasedLocked(job);
  if (state == v1::JOB_STATE_SUCCEEDED) ++stats_.succeeded;
  if (state == v1::JOB_STATE_FAILED) ++stats_.failed;
  if (state == v1::JOB_STATE_CANCELLED) ++stats_.cancelled;
  job.state = state;
  job.updated_ms = now;
  batch.mutations.push_back(UpdateJob{job});
  batch.durability = Durability::kDurable;
}

void JobQueue::RequeueLocked(JobRecord& job, int64_t now, WriteBatch& batch) {
  LeaveLeasedLocked(job);
  ++stats_.requeued;
  job.state = v1::JOB_STATE_QUEUED;
  job.lease_id.clear();
  job.updated_ms = now;
  queued_[job.seq] = job.id;
  batch.mutations.push_back(UpdateJob{job});
  work_cv_.notify_all();
}

std::string JobQueue::NewLeaseIdLocked(const std::string& job_id) {
  return absl::StrFormat("%s/%016x", job_id, rng_());
}

std::shared_future<absl::Status> JobQueue::SubmitLocked(WriteBatch batch) {
  return store_->Submit(std::move(batch));
}

absl::Status JobQueue::WaitCommitted(const std::shared_future<absl::Status>& f,
                                     const std::vector<std::string>& job_ids) {
  absl::Status s = f.get();
  if (s.ok()) return s;
  std::lock_guard<std::mutex> lock(mu_);
  for (const std::string& id : job_ids) {
    absl::StatusOr<std::optional<JobRecord>> stored = store_->FindJob(id);
    if (!stored.ok()) {
      spdlog::error("event=job_resync_failed job={} error=\"{}\"", id, stored.status().ToString());
      continue;
    }
    if (stored->has_value() && IsLive((*stored)->state)) {
      PutLiveLocked(**stored);
    } else {
      EraseLiveLocked(id);
    }
  }
  return absl::UnavailableError(absl::StrCat("database write failed: ", s.message()));
}

absl::StatusOr<v1::JobState> JobQueue::StoredState(const std::string& job_id) {
  absl::StatusOr<std::optional<JobRecord>> stored = store_->FindJob(job_id);
  if (!stored.ok()) return stored.status();
  if (!stored->has_value()) return absl::NotFoundError(absl::StrCat("job ", job_id, " not found"));
  return (*stored)->state;
}

bool JobQueue::CanRun(const JobRecord& job, const v1::Capabilities& caps) const {
  const v1::JobRequirements& r = job.requirements;
  return (r.backend() == v1::BACKEND_UNSPECIFIED || r.backend() == caps.backend()) &&
         r.min_device_memory_bytes() <= caps.device_memory_bytes();
}

absl::StatusOr<JobRecord> JobQueue::Submit(NewJob in) {
  if (in.max_attempts > kMaxMaxAttempts) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_attempts: must be <= ", kMaxMaxAttempts, ", got ", in.max_attempts));
  }
  std::unique_lock<std::mutex> lock(mu_);
  if (!in.idempotency_key.empty()) {
    std::optional<JobRecord> existing;
    if (auto k = keys_.find(in.idempotency_key); k != keys_.end()) {
      if (auto it = live_.find(k->second); it != live_.end()) existing = it->second;
    }
    if (!existing) {
      absl::StatusOr<std::optional<JobRecord>> stored =
          store_->FindJobByIdempotencyKey(in.idempotency_key);
      if (!stored.ok()) return stored.status();
      existing = std::move(*stored);
    }
    if (existing) return *existing;
  }
  const int64_t now = clock_->NowMs();
  JobRecord job;
  job.seq = next_seq_++;
  job.id = absl::StrFormat("job-%06d", job.seq);
  job.state = v1::JOB_STATE_QUEUED;
  job.name = std::move(in.name);
  job.campaign_id = std::move(in.campaign_id);
  job.idempotency_key = std::move(in.idempotency_key);
  job.requirements = in.requirements;
  job.max_attempts = in.max_attempts ? in.max_attempts : options_.default_max_attempts;
  job.created_ms = job.updated_ms = now;
  WriteBatch batch;
  if (in.spec_blob.size() <= kMaxCachedSpecBytes) specs_[job.id] = in.spec_blob;
  batch.mutations.push_back(InsertJob{job, std::move(in.spec_blob)});
  batch.mutations.push_back(Event(now, "submitted", job));
  std::shared_future<absl::Status> f = SubmitLocked(std::move(batch));
  PutLiveLocked(job);
  lock.unlock();
  // Wake pollers only after the insert is committed: a worker that takes the job then reads
  // its spec from the store.
  absl::Status s = WaitCommitted(f, {job.id});
  if (!s.ok()) {
    std::lock_guard<std::mutex> relock(mu_);
    keys_.erase(job.idempotency_key);
    specs_.erase(job.id);
    return s;
  }
  {
    std::lock_guard<std::mutex> relock(mu_);
    ++stats_.submitted;
  }
  work_cv_.notify_all();
  spdlog::debug("event=job_submitted job={} name=\"{}\"", job.id, job.name);
  return job;
}

absl::StatusOr<WorkerRecord> JobQueue::RegisterWorker(WorkerRecord worker) {
  std::unique_lock<std::mutex> lock(mu_);
  if (worker.id.empty()) worker.id = absl::StrFormat("w-%012x", rng_() & 0xffffffffffffULL);
  const int64_t now = clock_->NowMs();
  worker.registered_ms = worker.last_seen_ms = now;
  workers_[worker.id].record = worker;
  workers_[worker.id].stopped = false;
  WriteBatch batch;
  batch.durability = Durability::kRelaxed;
  batch.mutations.push_back(UpsertWorker{worker});
  batch.mutations.push_back(AppendEvent{now, "worker-registered", "", worker.id, "",
                                        worker.capabilities.ShortDebugString()});
  std::shared_future<absl::Status> f = SubmitLocked(std::move(batch));
  lock.unlock();
  if (absl::Status s = WaitCommitted(f, {}); !s.ok()) return s;
  spdlog::info("event=worker_registered worker={} host={} caps=\"{}\"", worker.id, worker.hostname,
               worker.capabilities.ShortDebugString());
  return worker;
}

absl::Status JobQueue::UnregisterWorker(const std::string& worker_id) {
  std::unique_lock<std::mutex> lock(mu_);
  auto w = workers_.find(worker_id);
  if (w == workers_.end()) {
    return absl::NotFoundError(absl::StrCat("worker_id: unknown worker '", worker_id, "'"));
  }
  const int64_t now = clock_->NowMs();
  w->second.stopped = true;
  w->second.record.last_seen_ms = now;
  WriteBatch batch;
  batch.durability = Durability::kRelaxed;
  batch.mutations.push_back(UpsertWorker{w->second.record});
  batch.mutations.push_back(AppendEvent{now, "worker-stopped", "", worker_id, "", ""});
  std::shared_future<absl::Status> f = SubmitLocked(std::move(batch));
  lock.unlock();
  if (absl::Status s = WaitCommitted(f, {}); !s.ok()) return s;
  spdlog::info("event=worker_stopped worker={}", worker_id);
  return absl::OkStatus();
}

absl::StatusOr<std::vector<LeaseGrant>> JobQueue::Acquire(const std::string& worker_id,
                                                          uint32_t max_jobs, int64_t wait_ms) {
  max_jobs = std::max<uint32_t>(max_jobs, 1);
  const auto deadline =
      std::chrono::steady_clock::now() +
      std::chrono::milliseconds(std::clamp<int64_t>(wait_ms, 0, options_.max_wait_ms));
  std::unique_lock<std::mutex> lock(mu_);
  auto w = workers_.find(worker_id);
  if (w == workers_.end()) {
    return absl::NotFoundError(
        absl::StrCat("worker_id: unknown worker '", worker_id, "'; call RegisterWorker first"));
  }
  // A worker never gets more than the batch it declared it can run.
  max_jobs = std::min(max_jobs, std::max<uint32_t>(w->second.record.capabilities.max_batch(), 1));
  std::vector<JobRecord> leased;
  WriteBatch batch;
  batch.durability = Durability::kRelaxed;
  while (true) {
    const int64_t now = clock_->NowMs();
    w->second.record.last_seen_ms = now;
    if (shutdown_) return std::vector<LeaseGrant>();
    ExpireDueLocked(now);
    for (auto it = queued_.begin(); it != queued_.end() && leased.size() < max_jobs;) {
      JobRecord& job = live_.at(it->second);
      if (!CanRun(job, w->second.record.capabilities)) {
        ++it;
        continue;
      }
      it = queued_.erase(it);
      ++stats_.started;
      dispatch_seconds_.Observe(static_cast<double>(now - job.updated_ms) / 1000.0);
      job.state = v1::JOB_STATE_LEASED;
      ++job.attempts;
      job.lease_id = NewLeaseIdLocked(job.id);
      job.worker_id = worker_id;
      job.lease_expires_ms = now + options_.lease_ms;
      job.updated_ms = now;
      expiry_.insert({job.lease_expires_ms, job.id});
      batch.mutations.push_back(UpdateJob{job});
      batch.mutations.push_back(Event(now, "leased", job, absl::StrCat("attempt ", job.attempts)));
      leased.push_back(job);
    }
    if (!leased.empty()) break;
    if (std::chrono::steady_clock::now() >= deadline) return std::vector<LeaseGrant>();
    ++w->second.polling;
    work_cv_.wait_until(lock, deadline);
    --w->second.polling;
  }
  std::vector<std::optional<std::string>> cached;
  bool all_cached = true;
  for (const JobRecord& j : leased) {
    auto spec = specs_.find(j.id);
    cached.push_back(spec == specs_.end() ? std::nullopt : std::optional(spec->second));
    all_cached = all_cached && cached.back().has_value();
  }
  std::shared_future<absl::Status> f = SubmitLocked(std::move(batch));
  lock.unlock();
  if (!all_cached) {  // the store's copy is read after our own commit, which follows the insert
    std::vector<std::string> ids;
    for (const JobRecord& j : leased) ids.push_back(j.id);
    if (absl::Status s = WaitCommitted(f, ids); !s.ok()) return s;
  }
  std::vector<LeaseGrant> grants;
  for (size_t i = 0; i < leased.size(); ++i) {
    JobRecord& j = leased[i];
    std::string spec;
    if (cached[i]) {
      spec = std::move(*cached[i]);
    } else {
      absl::StatusOr<std::string> stored = store_->LoadSpec(j.id);
      if (!stored.ok()) return stored.status();  // the lease expires and the job is retried
      spec = std::move(*stored);
    }
    spdlog::debug("event=job_leased job={} lease={} worker={} attempt={} max_attempts={}", j.id,
                  j.lease_id, worker_id, j.attempts, j.max_attempts);
    grants.push_back(LeaseGrant{std::move(j), std::move(spec)});
  }
  return grants;
}

absl::StatusOr<HeartbeatReply> JobQueue::Heartbeat(const std::string& worker_id,
                                                   const std::string& lease_id,
                                                   const v1::JobProgress& progress) {
  std::unique_lock<std::mutex> lock(mu_);
  const int64_t now = clock_->NowMs();
  if (auto w = workers_.find(worker_id); w != workers_.end()) w->second.record.last_seen_ms = now;
  ExpireDueLocked(now);
  auto it = live_.find(JobIdOfLease(lease_id));
  if (it == live_.end() || !HoldsLease(it->second, lease_id, worker_id)) {
    return HeartbeatReply{};
  }
  JobRecord& job = it->second;
  expiry_.erase({job.lease_expires_ms, job.id});
  job.lease_expires_ms = now + options_.lease_ms;
  expiry_.insert({job.lease_expires_ms, job.id});
  job.progress = progress;
  job.updated_ms = now;
  WriteBatch batch;
  batch.durability = Durability::kRelaxed;
  batch.mutations.push_back(UpdateJob{job});
  if (auto w = workers_.find(worker_id); w != workers_.end()) {
    batch.mutations.push_back(UpsertWorker{w->second.record});
  }
  const HeartbeatReply reply{true, job.cancel_requested, job.lease_expires_ms};
  std::shared_future<absl::Status> f = SubmitLocked(std::move(batch));
  const std::string job_id = job.id;
  lock.unlock();
  if (absl::Status s = WaitCommitted(f, {job_id}); !s.ok()) return s;
  return reply;
}

absl::StatusOr<std::string> JobQueue::LiveLeaseJob(const std::string& worker_id,
                                                   const std::string& lease_id) {
  std::unique_lock<std::mutex> lock(mu_);
  ExpireDueLocked(clock_->NowMs());
  auto it = live_.find(JobIdOfLease(lease_id));
  if (it == live_.end() || !HoldsLease(it->second, lease_id, worker_id)) {
    return absl::FailedPreconditionError(
        absl::StrCat("lease_id: ", lease_id, " is not a live lease of worker ", worker_id));
  }
  return it->second.id;
}

absl::StatusOr<v1::JobState> JobQueue::StateForNonHolder(
    std::unique_lock<std::mutex>& lock,
    std::unordered_map<std::string, JobRecord>::const_iterator it, const std::string& job_id) {
  std::optional<v1::JobState> live_state;
  if (it != live_.end()) live_state = it->second.state;
  lock.unlock();
  if (live_state) return *live_state;
  return StoredState(job_id);
}

absl::StatusOr<CompleteReply> JobQueue::Complete(
    const std::string& worker_id, const std::string& lease_id,
    std::shared_ptr<const v1::SimulationResult> result) {
  const std::string job_id = JobIdOfLease(lease_id);
  if (job_id.empty())
    return absl::NotFoundError(absl::StrCat("lease_id: unknown lease '", lease_id, "'"));
  std::string blob = result->SerializeAsString();  // outside the lock: results can be large
  std::unique_lock<std::mutex> lock(mu_);
  const int64_t now = clock_->NowMs();
  ExpireDueLocked(now);
  auto it = live_.find(job_id);
  if (it == live_.end() || !HoldsLease(it->second, lease_id, worker_id)) {
    spdlog::info("event=completion_ignored job={} lease={} worker={} reason=late_or_duplicate",
                 job_id, lease_id, worker_id);
    absl::StatusOr<v1::JobState> state = StateForNonHolder(lock, it, job_id);
    if (!state.ok()) return state.status();
    return CompleteReply{false, *state};
  }
  JobRecord& job = it->second;
  WriteBatch batch;
  CompleteReply reply;
  if (job.cancel_requested) {
    job.error = "cancelled by request";
    FinishLocked(job, v1::JOB_STATE_CANCELLED, now, batch);
    batch.mutations.push_back(Event(now, "cancelled", job, "result dropped"));
  } else {
    // A finished job is 100 % done, whatever its last heartbeat said.
    job.progress.set_fraction(1.0);
    job.progress.set_steps(result->facts().steps());
    job.progress.set_model_time_s(result->facts().model_time_s());
    FinishLocked(job, v1::JOB_STATE_SUCCEEDED, now, batch);
    batch.mutations.push_back(
        InsertResult{job.id, lease_id, std::move(result), std::move(blob), now});
    batch.mutations.push_back(Event(now, "succeeded", job));
    reply.recorded = true;
  }
  reply.state = job.state;
  std::shared_future<absl::Status> f = SubmitLocked(std::move(batch));
  EraseLiveLocked(job_id);
  lock.unlock();
  if (absl::Status s = WaitCommitted(f, {job_id}); !s.ok()) return s;
  spdlog::debug("event=job_completed job={} lease={} worker={} state={}", job_id, lease_id,
                worker_id, v1::JobState_Name(reply.state));
  return reply;
}

absl::StatusOr<v1::JobState> JobQueue::Fail(const std::string& worker_id,
                                            const std::string& lease_id, const std::string& error,
                                            bool retryable) {
  const std::string job_id = JobIdOfLease(lease_id);
  if (job_id.empty())
    return absl::NotFoundError(absl::StrCat("lease_id: unknown lease '", lease_id, "'"));
  std::unique_lock<std::mutex> lock(mu_);
  const int64_t now = clock_->NowMs();
  ExpireDueLocked(now);
  auto it = live_.find(job_id);
  if (it == live_.end() || !HoldsLease(it->second, lease_id, worker_id)) {
    return StateForNonHolder(lock, it, job_id);
  }
  JobRecord& job = it->second;
  job.error = error;
  WriteBatch batch;
  batch.durability = Durability::kRelaxed;
  if (job.cancel_requested) {
    FinishLocked(job, v1::JOB_STATE_CANCELLED, now, batch);
    batch.mutations.push_back(Event(now, "cancelled", job, error));
  } else if (retryable && job.attempts < job.max_attempts) {
    batch.mutations.push_back(Event(now, "requeued", job, error));
    RequeueLocked(job, now, batch);
  } else {
    FinishLocked(job, v1::JOB_STATE_FAILED, now, batch);
    batch.mutations.push_back(Event(now, "failed", job, error));
  }
  const v1::JobState state = job.state;
  std::shared_future<absl::Status> f = SubmitLocked(std::move(batch));
  if (!IsLive(state)) EraseLiveLocked(job_id);
  lock.unlock();
  if (absl::Status s = WaitCommitted(f, {job_id}); !s.ok()) return s;
  spdlog::info("event=job_failed job={} lease={} worker={} retryable={} error=\"{}\" state={}",
               job_id, lease_id, worker_id, retryable, error, v1::JobState_Name(state));
  return state;
}

absl::StatusOr<JobRecord> JobQueue::Cancel(const std::string& job_id) {
  std::unique_lock<std::mutex> lock(mu_);
  const int64_t now = clock_->NowMs();
  ExpireDueLocked(now);
  auto it = live_.find(job_id);
  if (it == live_.end()) {
    lock.unlock();
    absl::StatusOr<std::optional<JobRecord>> stored = store_->FindJob(job_id);
    if (!stored.ok()) return stored.status();
    if (!stored->has_value())
      return absl::NotFoundError(absl::StrCat("id: job '", job_id, "' not found"));
    return **stored;  // already finished: cancelling is a no-op
  }
  JobRecord& job = it->second;
  WriteBatch batch;
  if (job.state == v1::JOB_STATE_QUEUED) {
    queued_.erase(job.seq);
    job.error = "cancelled by request";
    FinishLocked(job, v1::JOB_STATE_CANCELLED, now, batch);
    batch.mutations.push_back(Event(now, "cancelled", job));
  } else {
    job.cancel_requested = true;
    job.updated_ms = now;
    batch.mutations.push_back(UpdateJob{job});
    batch.mutations.push_back(Event(now, "cancel-requested", job));
  }
  const JobRecord copy = job;
  std::shared_future<absl::Status> f = SubmitLocked(std::move(batch));
  if (!IsLive(copy.state)) EraseLiveLocked(job_id);
  lock.unlock();
  if (absl::Status s = WaitCommitted(f, {job_id}); !s.ok()) return s;
  spdlog::info("event=job_cancel job={} state={}", job_id, v1::JobState_Name(copy.state));
  return copy;
}

int JobQueue::ExpireLeases() {
  std::lock_guard<std::mutex> lock(mu_);
  return ExpireDueLocked(clock_->NowMs());
}

int JobQueue::ExpireDueLocked(int64_t now) {
  WriteBatch batch;
  batch.durability = Durability::kRelaxed;
  std::vector<std::string> finished;
  int count = 0;
  while (!expiry_.empty() && expiry_.begin()->first <= now) {
    JobRecord& job = live_.at(expiry_.begin()->second);
    ++count;
    const std::string why = absl::StrCat("lease expired (worker ", job.worker_id, ")");
    batch.mutations.push_back(Event(now, "lease-expired", job, why));
    if (job.cancel_requested) {
      job.error = "cancelled by request (lease expired)";
      FinishLocked(job, v1::JOB_STATE_CANCELLED, now, batch);
    } else if (job.attempts >= job.max_attempts) {
      job.error = why;
      FinishLocked(job, v1::JOB_STATE_FAILED, now, batch);
    } else {
      job.error = why;
      RequeueLocked(job, now, batch);
    }
    spdlog::warn(
        "event=lease_expired job={} worker={} reason=\"{}\" state={} attempt={} max_attempts={}",
        job.id, job.worker_id, why, v1::JobState_Name(job.state), job.attempts, job.max_attempts);
    if (!IsLive(job.state)) finished.push_back(job.id);
  }
  for (const std::string& id : finished) EraseLiveLocked(id);
  stats_.leases_expired += static_cast<uint64_t>(count);
  // Nobody waits for this commit; a failure is logged by the store, and the job's next
  // operation sees the in-memory state (the database catches up at the next write of it).
  if (count > 0) SubmitLocked(std::move(batch));
  return count;
}

std::vector<WorkerView> JobQueue::ListWorkers() {
  std::lock_guard<std::mutex> lock(mu_);
  const int64_t now = clock_->NowMs();
  std::vector<WorkerView> out;
  for (const auto& [id, w] : workers_) {
    WorkerView v;
    v.worker = w.record;
    v.stopped = w.stopped;
    v.alive = Alive(w, now);
    for (const auto& [job_id, job] : live_) {
      if (job.state == v1::JOB_STATE_LEASED && job.worker_id == id) v.job_ids.push_back(job_id);
    }
    std::sort(v.job_ids.begin(), v.job_ids.end());
    out.push_back(std::move(v));
  }
  std::sort(out.begin(), out.end(),
            [](const WorkerView& a, const WorkerView& b) { return a.worker.id < b.worker.id; });
  return out;
}

bool JobQueue::Alive(const WorkerState& w, int64_t now) const {
  // A worker that said goodbye (clean stop) is gone at once.
  return !w.stopped && (w.polling > 0 || now - w.record.last_seen_ms <= options_.lease_ms);
}

QueueStats JobQueue::GetStats() {
  std::lock_guard<std::mutex> lock(mu_);
  QueueStats s = stats_;
  for (const auto& [id, job] : live_) {
    if (job.state == v1::JOB_STATE_QUEUED) ++s.queued;
    if (job.state == v1::JOB_STATE_LEASED) ++s.leased;
  }
  const int64_t now = clock_->NowMs();
  for (const auto& [id, w] : workers_) {
    ++s.workers_known;
    if (Alive(w, now)) ++s.workers_alive;
  }
  s.dispatch_seconds = dispatch_seconds_.Read();
  return s;
}

void JobQueue::Shutdown() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    shutdown_ = true;
  }
  work_cv_.notify_all();
}

}  // namespace bpmcal::server
