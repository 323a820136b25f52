// bpmcal-worker's main loop: register, long-poll AcquireJob for up to max_batch jobs, run the
// leased jobs as one batch through a JobRunner while heartbeating each lease, report each
// one's CompleteJob/FailJob with retries keyed by its lease id as soon as that job ends, while
// the rest of the batch runs on (docs/service.md "Batches").
// Everything below holds per job, for each member of a batch alike.
//
// Failure handling (docs/service.md "Worker"):
// - coordinator unreachable / restarted: back off (100 ms doubling to 5 s, jittered), register
//   again, continue; a result that is ready is uploaded with the same lease id until accepted
//   or the retry budget is spent (a duplicate is answered OK by the coordinator).
// - heartbeat says cancel: the run is stopped, FailJob(retryable=false, "cancelled by
//   coordinator"). Lease no longer valid: the run is stopped and abandoned (no report).
// - a spec naming a bed (bed_sha256): the bed file is fetched from the coordinator, verified by
//   its hash, cached on disk by hash and merged (artifact_cache.h); a hash mismatch or a bed
//   that does not load fails the job for good, an unreachable coordinator retryably.
// - divergence or a bad spec (ABORTED, INVALID_ARGUMENT, FAILED_PRECONDITION, OUT_OF_RANGE):
//   FailJob(retryable=false, reason); other solver errors: FailJob(retryable=true).
// - preflight.h: a spec over the resource limits fails at once (retryable=false); one whose
//   memory estimate exceeds this worker's memory (beside the batch's members before it) is
//   handed back (retryable=true) with the numbers; a result with a non-finite number or larger than
//   max_upload_bytes fails the job (retryable=false) naming the field / the size. A CompleteJob
//   refused for any non-transient code (RESOURCE_EXHAUSTED included) fails the job with that
//   reason.
// - RequestShutdown: no new jobs; the running batch may finish within the drain period, else
//   each member still running is stopped and handed back with FailJob(retryable=true, "worker
//   shutting down"); leases of the batch not yet started are handed back the same way.
// - an exception out of the runner: a lone job fails (retryable=false), the members of a
//   batch are handed back (retryable=true: the culprit is unknown).
// - files of the run (VTK snapshots, within file_budget_bytes) are uploaded before CompleteJob
//   (PutJobArtifact, retried like reports); a file that cannot be stored is logged and the
//   result completed anyway.
// - UNAUTHENTICATED / PERMISSION_DENIED, or INVALID_ARGUMENT from RegisterWorker (a bad
//   --id): Run returns that status (retrying cannot fix a configuration error).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "bpmcal/v1/service.grpc.pb.h"
#include "worker/artifact_cache.h"
#include "worker/backoff.h"
#include "worker/heartbeat.h"
#include "worker/job_runner.h"
#include "worker/preflight.h"

namespace bpmcal::worker {

struct WorkerConfig {
  std::string worker_id;  // stable name, e.g. "host:cpu"; must not be empty
  std::string hostname;
  std::string token;  // worker-role token; empty = none
  // Jobs one AcquireJob may hand out, run as one batch (--batch); 0 = the runner's
  // Capabilities().max_batch (CPU 1; CUDA one member per multiprocessor), at least 1.
  uint32_t max_batch = 0;
  uint32_t poll_wait_ms = 10000;                          // AcquireJob.wait_ms (long-poll bound)
  std::chrono::milliseconds drain{30000};                 // grace period after RequestShutdown
  std::chrono::milliseconds report_retry_budget{120000};  // Complete/FailJob retries, total
  // A result serialized larger than this fails the job at once (preflight.h), never uploaded.
  uint64_t max_upload_bytes = kDefaultMaxUploadBytes;
  // Most bytes of files (VTK snapshots) one job uploads as job artifacts (--vtk-mib); 0 = none.
  size_t file_budget_bytes = size_t{64} << 20;
  // TEST-ONLY fault injection: abort() when starting a job whose name (Lease.job_name, or
  // the spec's scenario.name) equals this. Empty = off.
  std::string fault_crash_on_job_name;
  // TEST-ONLY fault injection: a job with this name stops at its first progress report and
  // waits there (polling RunControl::cancelled every 20 ms) until it is cancelled, drained or
  // its lease is lost. Makes "kill / drain / cancel mid-job" tests independent of speed. In a
  // batch it stops at its first progress report at which no member without that name is still
  // running (those run to their ends and are reported first); a batch of such jobs only stops
  // at the first report of any of them.
  std::string fault_stall_on_job_name;
  // Where fetched artifacts (bed files) are cached by hash; empty = "<$TMPDIR or /tmp>/
  // bpmcal-artifacts-<worker_id>" (artifact_cache.h).
  std::string artifact_cache_dir;
};

struct WorkerCounters {
  std::atomic<uint64_t> completed{0};  // CompleteJob accepted (recorded or duplicate)
  std::atomic<uint64_t> failed{0};     // FailJob sent (any reason)
  std::atomic<uint64_t> abandoned{0};  // lease lost while running
  std::atomic<uint64_t> registrations{0};
};

class Worker {
 public:
  // `stub` and `runner` are owned. The stub's channel should have a short reconnect backoff
  // (net::MakeChannel does).
  Worker(WorkerConfig config, std::unique_ptr<v1::WorkerService::StubInterface> stub,
         std::unique_ptr<JobRunner> runner);

  // Runs until RequestShutdown (returns OK once the current batch is finished or handed back)
  // or until the coordinator refuses the token (UNAUTHENTICATED/PERMISSION_DENIED) or the
  // registration (INVALID_ARGUMENT).
  // Call once, from one thread.
  absl::Status Run();

  // Thread-safe; not async-signal-safe (call it from a signal-waiting thread, not a handler).
  // Idempotent: the drain deadline is set by the first call.
  void RequestShutdown();

  const WorkerCounters& counters() const { return counters_; }

 private:
  absl::Status Register();
  // Tells the coordinator of a clean exit (UnregisterWorker), so it shows this worker stopped.
  void Unregister();
  absl::StatusOr<v1::AcquireJobResponse> Acquire();
  // The leases of one acquire: prepared one by one, run as one JobRunner::RunBatch, each
  // member reported on its own lease as soon as it ends, while the others run on. Threads: the
  // calling (Run's) thread prepares and runs the batch; the runner hands each member's outcome
  // over on that thread, which only queues it; one reporting thread per batch (SerialThread)
  // uploads and reports the members in the order they ended and then stops heartbeating their
  // leases; the Heartbeater's thread beats the leases not yet reported. Returns once every
  // lease is reported, handed back or abandoned.
  void RunBatch(const v1::AcquireJobResponse& batch);
  // Before the batch runs: the crash fault, a lease already cancelled or lost, the bed
  // artifacts and the preflight (against the worker's memory less *batch_bytes, the estimate
  // of the members prepared before; raised by this one when it fits). Returns the spec to run
  // and fills *control (progress to `state`, cancel from it, files into *files); nullopt when
  // the lease was already reported or abandoned. others_running: the batch's members not named
  // for the stall fault that are still running (read by that fault; outlives the run).
  std::optional<v1::SimulationSpec> PrepareLease(const v1::Lease& lease, LeaseState& state,
                                                 std::vector<JobFile>* files, uint64_t* batch_bytes,
                                                 const std::atomic<int>& others_running,
                                                 RunControl* control);
  // One member's outcome for its lease (CompleteJob with its files, FailJob retryable or not,
  // or nothing for a lost lease), on the batch's reporting thread (or the calling thread when
  // queueing failed): it touches only `lease`, `state`, thread-safe members (stub_, counters_,
  // the atomics) and worker_id_, which Run's thread does not change while a batch runs.
  // wall_s: from the batch's start to this member's end.
  void ReportOutcome(const v1::Lease& lease, const LeaseState& state,
                     absl::StatusOr<v1::SimulationResult> result, const std::vector<JobFile>& files,
                     double wall_s);
  // Retries `call` (one RPC attempt, returns its status) on transient codes with backoff
  // until OK, a permanent error or the report budget is spent.
  grpc::Status ReportWithRetry(const std::string& what, const std::string& lease_id,
                               const std::function<grpc::Status()>& call);
  // Uploads the run's files (PutJobArtifact, each retried like a report). False when one could
  // not be stored: the result is still completed, its files are then incomplete and
  // `bpmcal fetch --vtk` says so.
  bool UploadFiles(const v1::Lease& lease, const std::vector<JobFile>& files);
  grpc::Status UploadFile(const v1::Lease& lease, const JobFile& file);
  void Complete(const v1::Lease& lease, v1::SimulationResult result);
  void Fail(const v1::Lease& lease, const std::string& error, bool retryable);
  bool ShutdownRequested() const { return shutdown_.load(); }
  bool PastDrainDeadline() const;
  // Sleeps `delay` or until RequestShutdown, whichever is first.
  void SleepUnlessShutdown(std::chrono::milliseconds delay);

  const WorkerConfig config_;
  std::unique_ptr<v1::WorkerService::StubInterface> stub_;
  std::unique_ptr<JobRunner> runner_;
  std::unique_ptr<ArtifactCache> artifacts_;  // beds named by a job's spec (bed_sha256)
  WorkerCounters counters_;

  bool registered_ = false;  // Run's thread only
  std::string worker_id_;    // as confirmed by the coordinator; Run's thread only
  std::chrono::milliseconds heartbeat_interval_{1000};  // Run's thread only
  uint32_t max_batch_ = 1;  // config_.max_batch, or the runner's default (constructor)

  std::atomic<bool> shutdown_{false};
  mutable std::mutex mu_;
  std::condition_variable shutdown_cv_;
  std::chrono::steady_clock::time_point drain_deadline_;  // guarded by mu_
  grpc::ClientContext* acquire_context_ = nullptr;        // guarded by mu_; in-flight poll
};

}  // namespace bpmcal::worker
