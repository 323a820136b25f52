// JobQueue: the lease state machine (architecture.md principle 4) over a JobStore and a Clock.
//
//   QUEUED --Acquire--> LEASED --Complete--> SUCCEEDED
//     ^                   |  \--Fail(retryable, attempts < max) / lease expiry--> QUEUED
//     |                   |---Fail(non-retryable) / attempts == max--> FAILED
//     +--Cancel: QUEUED -> CANCELLED; LEASED -> cancel_requested, the next Heartbeat answers
//        cancel=true and the worker's Fail/Complete (or the lease's expiry) ends it CANCELLED.
//
// `attempts` counts leases handed out; it is raised at Acquire. A lease id is
// "<job id>/<random hex>", unique per attempt; only the current lease's Complete/Fail/Heartbeat
// count, anything else (late, duplicate, superseded) is answered OK and changes nothing.
//
// Consistency: all decisions are taken under one mutex on the in-memory copy of the live
// (QUEUED/LEASED) jobs; the matching WriteBatch is submitted to the store under the same
// mutex (so the database sees mutations in decision order), then the caller waits for the
// commit outside the mutex (so commits of many callers are grouped). A caller is answered
// only after its change is committed (Acquire excepted, see there). If a commit fails, the job
// is reloaded from the store.
//
// Time: lease expiry uses the injected Clock. Long-poll waits (Acquire's wait_ms) use the
// real steady clock. ExpireLeases() must be called periodically (the server does it every
// ~lease/20); every operation on a job also expires that job first, so a stale lease never
// wins because the ticker was late.
//
// Thread safety: all public methods are thread-safe.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "absl/status/statusor.h"
#include "common/metrics/metrics.h"
#include "server/queue/clock.h"
#include "server/store/job_store.h"

namespace bpmcal::server {

struct QueueOptions {
  int64_t lease_ms = 30000;
  int64_t heartbeat_ms = 7500;  // suggested to workers
  uint32_t default_max_attempts = 3;
  int64_t max_wait_ms = 30000;  // cap of Acquire's long poll
};

struct NewJob {
  std::string name;
  std::string campaign_id;
  v1::JobRequirements requirements;
  uint32_t max_attempts = 0;    // 0 -> QueueOptions::default_max_attempts
  std::string idempotency_key;  // "" = none
  std::string spec_blob;        // serialized, already validated SimulationSpec
};

struct LeaseGrant {
  JobRecord job;          // as leased (state LEASED, attempts raised)
  std::string spec_blob;  // serialized SimulationSpec
};

struct HeartbeatReply {
  bool lease_valid = false;
  bool cancel = false;
  int64_t expires_ms = 0;
};

struct CompleteReply {
  bool recorded = false;
  v1::JobState state = v1::JOB_STATE_UNSPECIFIED;  // the job's state after the call
};

// What the queue did since this process started, and what it holds now (the coordinator's
// metrics, docs/service.md "Metrics"). Counts are of transitions, so a job retried twice adds
// 3 to `started` and 2 to `requeued`.
struct QueueStats {
  uint64_t submitted = 0;  // new jobs (an idempotent re-submission is not counted)
  uint64_t started = 0;    // leases granted
  uint64_t succeeded = 0;  // jobs ended SUCCEEDED / FAILED / CANCELLED
  uint64_t failed = 0;
  uint64_t cancelled = 0;
  uint64_t requeued = 0;  // attempts handed back to QUEUED (retryable failure, expiry)
  uint64_t leases_expired = 0;
  int64_t queued = 0;  // live jobs now, by state
  int64_t leased = 0;
  int64_t workers_known = 0;  // as ListWorkers
  int64_t workers_alive = 0;
  // Seconds from a job becoming QUEUED (submission or requeue) to its lease, by the queue's
  // clock (ms resolution).
  metrics::Histogram::Snapshot dispatch_seconds;
};

struct WorkerView {
  WorkerRecord worker;
  std::vector<std::string> job_ids;  // jobs it holds live leases on
  bool alive = false;
  bool stopped = false;  // unregistered on a clean exit (until it registers again)
};

class JobQueue {
 public:
  // Loads the live jobs and the workers from `store` (which must outlive the queue), so leases
  // granted before a restart keep their expiry. INTERNAL if the store cannot be read.
  static absl::StatusOr<std::unique_ptr<JobQueue>> Create(JobStore* store, const Clock* clock,
                                                          QueueOptions options);
  ~JobQueue();

  // Adds a QUEUED job (durable before returning). With an idempotency key already used, returns
  // the existing job unchanged. INVALID_ARGUMENT for max_attempts > 100.
  absl::StatusOr<JobRecord> Submit(NewJob job);

  // Registers or re-registers a worker; "" as id assigns "w-<hex>". A re-registration keeps the
  // worker's leases (they run on or expire as usual). Returns the stored record.
  absl::StatusOr<WorkerRecord> RegisterWorker(WorkerRecord worker);

  // A clean exit: the worker is shown stopped (not alive) until it registers again. Its live
  // leases are left to expire as usual. Not persisted: after a coordinator restart the worker
  // is simply not alive. NOT_FOUND for an unknown worker.
  absl::Status UnregisterWorker(const std::string& worker_id);

  // Hands out up to min(max_jobs, capabilities.max_batch) (at least 1) QUEUED jobs the worker
  // can run, oldest first: job backend
  // UNSPECIFIED or equal to the worker's; min device memory <= the worker's. Waits up to
  // min(wait_ms, max_wait_ms) for one to arrive; an empty vector means none came.
  // NOT_FOUND if worker_id is not registered.
  // The lease is answered before its (relaxed) commit when the specs are in memory: that is
  // safe because a lease the database never saw only makes the job run again (its
  // Complete/Heartbeat then find no live lease), and every later mutation of the job is
  // submitted after it, so the database never sees them out of order.
  absl::StatusOr<std::vector<LeaseGrant>> Acquire(const std::string& worker_id, uint32_t max_jobs,
                                                  int64_t wait_ms);

  // Extends the lease to now + lease_ms and records progress. lease_valid=false (and nothing
  // changed) when lease_id is not the job's live lease or belongs to another worker.
  absl::StatusOr<HeartbeatReply> Heartbeat(const std::string& worker_id,
                                           const std::string& lease_id,
                                           const v1::JobProgress& progress);

  // The job of lease_id when it is that job's live lease and worker_id holds it (expired
  // leases are expired first); FAILED_PRECONDITION "lease_id: ... is not a live lease of worker
  // ..." otherwise. Changes nothing else. For uploads tied to a lease (PutJobArtifact).
  absl::StatusOr<std::string> LiveLeaseJob(const std::string& worker_id,
                                           const std::string& lease_id);

  // Records `result` if lease_id is the job's live lease: SUCCEEDED, recorded=true, durable.
  // A job with cancel_requested ends CANCELLED instead (result dropped, recorded=false).
  // Late/duplicate/unknown lease: OK, recorded=false. NOT_FOUND if the lease id names no job.
  absl::StatusOr<CompleteReply> Complete(const std::string& worker_id, const std::string& lease_id,
                                         std::shared_ptr<const v1::SimulationResult> result);

  // Ends the attempt: retryable and attempts < max_attempts -> QUEUED, else FAILED with
  // `error`; cancel_requested -> CANCELLED. Stale lease: OK, the job's current state.
  // NOT_FOUND if the lease id names no job.
  absl::StatusOr<v1::JobState> Fail(const std::string& worker_id, const std::string& lease_id,
                                    const std::string& error, bool retryable);

  // QUEUED -> CANCELLED; LEASED -> cancel_requested; a finished job is returned unchanged.
  // NOT_FOUND for an unknown id.
  absl::StatusOr<JobRecord> Cancel(const std::string& job_id);

  // Returns every expired lease's job to QUEUED (or FAILED at max attempts, CANCELLED when
  // cancel was requested). Returns how many leases expired. Does not wait for the commit.
  int ExpireLeases();

  // Workers known (registered now or before a restart), by id. alive: heard from within one
  // lease period, or waiting in Acquire now.
  std::vector<WorkerView> ListWorkers();

  // Wakes every waiting Acquire (they return empty) and refuses new waits. Idempotent.
  void Shutdown();

  // A consistent snapshot (taken under the queue's mutex). Thread-safe.
  QueueStats GetStats();

  const QueueOptions& options() const { return options_; }

 private:
  JobQueue(JobStore* store, const Clock* clock, QueueOptions options);

  struct WorkerState {
    WorkerRecord record;
    int polling = 0;       // Acquire calls waiting now
    bool stopped = false;  // UnregisterWorker since the last registration
  };

  // All *Locked methods require mu_.
  int ExpireDueLocked(int64_t now);  // submits its own batch; returns the count
  void PutLiveLocked(const JobRecord& job);
  void EraseLiveLocked(const std::string& job_id);
  void LeaveLeasedLocked(JobRecord& job);
  void FinishLocked(JobRecord& job, v1::JobState state, int64_t now, WriteBatch& batch);
  void RequeueLocked(JobRecord& job, int64_t now, WriteBatch& batch);
  std::string NewLeaseIdLocked(const std::string& job_id);
  std::shared_future<absl::Status> SubmitLocked(WriteBatch batch);
  // Waits for `f`; on a failed commit reloads `job_ids` from the store so memory matches the
  // database again, and returns UNAVAILABLE.
  absl::Status WaitCommitted(const std::shared_future<absl::Status>& f,
                             const std::vector<std::string>& job_ids);
  // The state of a job that is not (or no longer) live: the store's copy.
  absl::StatusOr<v1::JobState> StoredState(const std::string& job_id);
  // The state to report to a late or duplicate caller that does not hold the job's lease (`it`
  // is live_.find(job_id)): the live state if the job is still in memory, else the stored one.
  // Releases `lock` (held on mu_) before reading the store.
  absl::StatusOr<v1::JobState> StateForNonHolder(
      std::unique_lock<std::mutex>& lock,
      std::unordered_map<std::string, JobRecord>::const_iterator it, const std::string& job_id);
  bool CanRun(const JobRecord& job, const v1::Capabilities& caps) const;
  // Heard from within one lease period, or waiting in Acquire now (requires mu_).
  bool Alive(const WorkerState& w, int64_t now) const;

  JobStore* const store_;
  const Clock* const clock_;
  const QueueOptions options_;

  std::mutex mu_;
  std::condition_variable work_cv_;  // a job became QUEUED, or shutdown
  bool shutdown_ = false;
  int64_t next_seq_ = 1;
  std::unordered_map<std::string, JobRecord> live_;    // QUEUED/LEASED, by id
  std::map<int64_t, std::string> queued_;              // seq -> id, FIFO order
  std::unordered_map<std::string, std::string> keys_;  // idempotency key -> job id
  // Specs of live jobs submitted in this process, up to kMaxCachedSpecBytes each, so that
  // Acquire needs neither a read nor to wait for the lease's commit (see Acquire).
  std::unordered_map<std::string, std::string> specs_;
  std::set<std::pair<int64_t, std::string>> expiry_;  // (lease expiry, id) of LEASED jobs
  std::unordered_map<std::string, WorkerState> workers_;
  std::mt19937_64 rng_;
  QueueStats stats_;  // counters only (the gauges are filled by GetStats); guarded by mu_
  metrics::Histogram dispatch_seconds_{metrics::LatencyBoundsSeconds()};
};

}  // namespace bpmcal::server
