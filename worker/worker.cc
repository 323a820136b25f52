#include "worker/worker.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <new>
#include <optional>
#include <thread>

#include "absl/strings/str_cat.h"
#include "common/net/connection.h"
#include "spdlog/spdlog.h"
#include "worker/preflight.h"
#include "worker/serial_thread.h"

namespace bpmcal::worker {
namespace {

using std::chrono::milliseconds;

bool IsAuthError(grpc::StatusCode code) {
  return code == grpc::StatusCode::UNAUTHENTICATED || code == grpc::StatusCode::PERMISSION_DENIED;
}

// Codes after which the same request may succeed later: the coordinator is away, restarting
// or its store is busy (UNKNOWN included: a connection the coordinator's death cut mid-call
// can end as "UNKNOWN: Stream removed"). Not RESOURCE_EXHAUSTED: a message over the size
// limit stays over it (issue 7: retrying one for 120 s lost the real cause).
bool IsTransient(grpc::StatusCode code) {
  return code == grpc::StatusCode::UNAVAILABLE || code == grpc::StatusCode::DEADLINE_EXCEEDED ||
         code == grpc::StatusCode::ABORTED || code == grpc::StatusCode::INTERNAL ||
         code == grpc::StatusCode::UNKNOWN;
}

// Solver outcomes that re-running cannot change: the same spec gives the same bits.
bool IsPermanentSolverError(absl::StatusCode code) {
  return code == absl::StatusCode::kInvalidArgument ||
         code == absl::StatusCode::kFailedPrecondition || code == absl::StatusCode::kAborted ||
         code == absl::StatusCode::kOutOfRange;
}

uint64_t SeedFrom(const std::string& s) {
  uint64_t h = 1469598103934665603ULL;  // FNV-1a 64
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

const std::string& JobName(const v1::Lease& lease) {
  return lease.job_name().empty() ? lease.spec().scenario().name() : lease.job_name();
}

}  // namespace

Worker::Worker(WorkerConfig config, std::unique_ptr<v1::WorkerService::StubInterface> stub,
               std::unique_ptr<JobRunner> runner)
    : config_(std::move(config)),
      stub_(std::move(stub)),
      runner_(std::move(runner)),
      worker_id_(config_.worker_id),
      max_batch_(config_.max_batch > 0 ? config_.max_batch
                                       : std::max(runner_->Capabilities().max_batch(), 1u)) {
  std::string dir = config_.artifact_cache_dir;
  if (dir.empty()) {
    const char* tmp = std::getenv("TMPDIR");
    dir = absl::StrCat(tmp != nullptr && *tmp ? tmp : "/tmp", "/bpmcal-artifacts-",
                       config_.worker_id);
    for (char& c : dir) c = c == ':' ? '_' : c;
  }
  artifacts_ = std::make_unique<ArtifactCache>(dir, stub_.get(), config_.token);
}

void Worker::RequestShutdown() {
  std::lock_guard<std::mutex> lock(mu_);
  if (shutdown_.exchange(true)) return;
  drain_deadline_ = std::chrono::steady_clock::now() + config_.drain;
  if (acquire_context_ != nullptr) acquire_context_->TryCancel();
  shutdown_cv_.notify_all();
  spdlog::info("event=shutdown_requested worker={} drain_ms={}", config_.worker_id,
               config_.drain.count());
}

bool Worker::PastDrainDeadline() const {
  if (!shutdown_.load()) return false;
  std::lock_guard<std::mutex> lock(mu_);
  return std::chrono::steady_clock::now() >= drain_deadline_;
}

void Worker::SleepUnlessShutdown(milliseconds delay) {
  std::unique_lock<std::mutex> lock(mu_);
  shutdown_cv_.wait_for(lock, delay, [this] { return shutdown_.load(); });
}

absl::Status Worker::Run() {
  Backoff backoff(milliseconds(100), milliseconds(5000), 0.2, SeedFrom(config_.worker_id));
  while (!ShutdownRequested()) {
    if (!registered_) {
      const absl::Status status = Register();
      if (!status.ok()) {
        if (IsAuthError(static_cast<grpc::StatusCode>(status.code()))) return status;
        // A refused registration (e.g. an --id with characters the coordinator does not
        // accept) is a configuration error that retrying cannot fix.
        if (absl::IsInvalidArgument(status)) return status;
        const milliseconds delay = backoff.Next();
        spdlog::warn("event=register_failed worker={} error=\"{}\" retry_in_ms={}",
                     config_.worker_id, status.ToString(), delay.count());
        SleepUnlessShutdown(delay);
        continue;
      }
      backoff.Reset();
    }
    absl::StatusOr<v1::AcquireJobResponse> batch = Acquire();
    if (!batch.ok()) {
      const auto code = static_cast<grpc::StatusCode>(batch.status().code());
      if (IsAuthError(code)) return batch.status();
      if (code == grpc::StatusCode::CANCELLED && ShutdownRequested()) break;
      // Whatever went wrong, register again before the next poll: after a coordinator
      // restart (or a fresh database) this worker may be unknown to it.
      registered_ = false;
      const milliseconds delay = backoff.Next();
      spdlog::warn("event=acquire_failed worker={} error=\"{}\" retry_in_ms={}", worker_id_,
                   batch.status().ToString(), delay.count());
      SleepUnlessShutdown(delay);
      continue;
    }
    backoff.Reset();
    if (batch->leases_size() > 0) RunBatch(*batch);
  }
  if (registered_) Unregister();
  spdlog::info("event=stopped worker={} completed={} failed={} abandoned={}", worker_id_,
               counters_.completed.load(), counters_.failed.load(), counters_.abandoned.load());
  return absl::OkStatus();
}

absl::Status Worker::Register() {
  v1::RegisterWorkerRequest request;
  request.set_worker_id(config_.worker_id);
  request.set_hostname(config_.hostname);
  *request.mutable_capabilities() = runner_->Capabilities();
  request.mutable_capabilities()->set_max_batch(max_batch_);
  v1::RegisterWorkerResponse response;
  grpc::ClientContext context;
  net::PrepareContext(&context, config_.token, milliseconds(5000));
  const grpc::Status status = stub_->RegisterWorker(&context, request, &response);
  if (!status.ok()) return net::ToAbsl(status);
  if (!response.worker_id().empty()) worker_id_ = response.worker_id();
  if (response.heartbeat_interval_ms() > 0) {
    heartbeat_interval_ = milliseconds(response.heartbeat_interval_ms());
  } else if (response.lease_ms() > 0) {
    heartbeat_interval_ = milliseconds(response.lease_ms() / 4);
  } else if (response.lease_seconds() > 0) {
    heartbeat_interval_ = milliseconds(response.lease_seconds() * 1000 / 4);
  }
  registered_ = true;
  counters_.registrations++;
  spdlog::info(
      "event=registered worker={} heartbeat_ms={} lease_ms={} backend={} threads={} max_batch={}",
      worker_id_, heartbeat_interval_.count(), response.lease_ms(),
      v1::Backend_Name(request.capabilities().backend()), request.capabilities().threads(),
      max_batch_);
  return absl::OkStatus();
}

void Worker::Unregister() {
  // Best effort, briefly: a coordinator that is away will see the lease period pass instead.
  v1::UnregisterWorkerRequest request;
  request.set_worker_id(worker_id_);
  v1::UnregisterWorkerResponse response;
  grpc::ClientContext context;
  net::PrepareContext(&context, config_.token, milliseconds(2000));
  const grpc::Status status = stub_->UnregisterWorker(&context, request, &response);
  if (status.ok()) {
    spdlog::info("event=unregistered worker={}", worker_id_);
  } else {
    spdlog::warn("event=unregister_failed worker={} error=\"{}\"", worker_id_,
                 status.error_message());
  }
}

absl::StatusOr<v1::AcquireJobResponse> Worker::Acquire() {
  v1::AcquireJobRequest request;
  request.set_worker_id(worker_id_);
  request.set_max_jobs(max_batch_);
  request.set_wait_ms(config_.poll_wait_ms);
  v1::AcquireJobResponse response;
  grpc::ClientContext context;
  // The long poll may take wait_ms; allow 5 s more for the reply before calling it lost.
  net::PrepareContext(&context, config_.token, milliseconds(config_.poll_wait_ms + 5000));
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (shutdown_.load()) return absl::CancelledError("shutting down");
    acquire_context_ = &context;
  }
  const grpc::Status status = stub_->AcquireJob(&context, request, &response);
  {
    std::lock_guard<std::mutex> lock(mu_);
    acquire_context_ = nullptr;
  }
  if (!status.ok()) return net::ToAbsl(status);
  return response;
}

void Worker::RunBatch(const v1::AcquireJobResponse& batch) {
  Heartbeater heartbeater(stub_.get(), worker_id_, config_.token, heartbeat_interval_);
  const int n = batch.leases_size();
  std::vector<std::shared_ptr<LeaseState>> states;
  for (const v1::Lease& lease : batch.leases())
    states.push_back(heartbeater.Track(lease.lease_id()));
  // Every lease is prepared (artifacts, preflight); the runnable ones run as one batch on the
  // runner, each with its own progress, cancel and files, and each is reported on its own as
  // soon as it ends. `files` is sized once: the controls keep pointers to its entries.
  std::vector<std::vector<JobFile>> files(n);
  std::vector<v1::SimulationSpec> specs;
  std::vector<RunControl> controls;
  std::vector<int> member_lease;       // member -> lease index
  std::vector<bool> stall_named;       // member -> its name is --fault-stall-on-job-name's
  std::atomic<int> others_running{0};  // members not stall_named and not yet ended
  uint64_t batch_bytes = 0;            // memory estimate of the members so far (preflight.h)
  for (int i = 0; i < n; ++i) {
    const v1::Lease& lease = batch.leases(i);
    if (ShutdownRequested()) {
      Fail(lease, "worker shutting down", /*retryable=*/true);
      continue;
    }
    // Nothing a job does may end the worker: an allocation failure anywhere in running,
    // checking or serializing it fails that job (the same spec would fail the same way).
    try {
      RunControl control;
      std::optional<v1::SimulationSpec> spec =
          PrepareLease(lease, *states[i], &files[i], &batch_bytes, others_running, &control);
      if (spec) {
        specs.push_back(*std::move(spec));
        controls.push_back(std::move(control));
        member_lease.push_back(i);
        stall_named.push_back(!config_.fault_stall_on_job_name.empty() &&
                              JobName(lease) == config_.fault_stall_on_job_name);
        if (!stall_named.back()) ++others_running;
      }
    } catch (const std::bad_alloc&) {
      Fail(lease, "worker out of memory while preparing the job", false);
    } catch (const std::exception& e) {
      Fail(lease, absl::StrCat("worker error: ", e.what()), false);
    }
  }
  if (!specs.empty()) {
    spdlog::info("event=batch_started worker={} members={} leases={}", worker_id_, specs.size(), n);
    const auto start = std::chrono::steady_clock::now();
    std::vector<bool> handed(specs.size(), false);  // the runner thread's only
    std::string thrown;  // RunBatch must not throw; if it does, no unreported member has a result
    {
      // A member's report (uploads, CompleteJob/FailJob, their retries) runs on `reporter`,
      // not in the runner's callback: the runner thread only queues the outcome and goes on
      // stepping the other members, which never wait for the network. Reports run in the order
      // the members ended; the reporter is joined (every report done) before this block ends.
      SerialThread reporter;
      const auto report = [this, &batch, &states, &heartbeater](
                              int i, absl::StatusOr<v1::SimulationResult> outcome,
                              const std::vector<JobFile>& member_files, double wall_s) {
        const v1::Lease& lease = batch.leases(i);
        try {
          ReportOutcome(lease, *states[i], std::move(outcome), member_files, wall_s);
        } catch (const std::bad_alloc&) {
          Fail(lease, "worker out of memory while running or uploading the job", false);
        } catch (const std::exception& e) {
          Fail(lease, absl::StrCat("worker error: ", e.what()), false);
        }
        // Reported: its lease needs no more heartbeats (the others' go on).
        heartbeater.Untrack(lease.lease_id());
      };
      const MemberOutcomeSink on_outcome = [&](std::size_t m,
                                               absl::StatusOr<v1::SimulationResult> outcome) {
        if (m >= specs.size() || handed[m]) return;  // not a member, or handed over twice
        handed[m] = true;
        if (!stall_named[m]) --others_running;
        const int i = member_lease[m];
        const double wall_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        struct Handed {
          absl::StatusOr<v1::SimulationResult> outcome;
          std::vector<JobFile> files;
        };
        std::shared_ptr<Handed> item;
        try {
          item = std::make_shared<Handed>();  // allocated before anything is moved into it
          item->outcome = std::move(outcome);
          item->files = std::move(files[i]);
          reporter.Post([report, item, i, wall_s] {
            report(i, std::move(item->outcome), item->files, wall_s);
          });
        } catch (...) {
          // Out of memory queueing it: report it here instead (the others wait meanwhile).
          if (item)
            report(i, std::move(item->outcome), item->files, wall_s);
          else
            report(i, std::move(outcome), files[i], wall_s);
        }
      };
      try {
        runner_->RunBatch(specs, controls, on_outcome);
      } catch (const std::bad_alloc&) {
        thrown = "worker out of memory while running the job";
      } catch (const std::exception& e) {
        thrown = absl::StrCat("worker error: ", e.what());
      }
      const double wall_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      spdlog::info("event=batch_finished worker={} members={} wall_s={:.3f}", worker_id_,
                   specs.size(), wall_s);
    }
    if (thrown.empty() && std::find(handed.begin(), handed.end(), false) != handed.end()) {
      thrown = "the runner did not return one result per job";
    }
    // A lone job would fail the same way again; in a batch the culprit is unknown and alone
    // (or in a smaller batch) each member may fit: hand them back.
    const bool retryable = specs.size() > 1;
    for (std::size_t m = 0; m < specs.size(); ++m) {
      if (!handed[m]) Fail(batch.leases(member_lease[m]), thrown, retryable);
    }
  }
  for (const v1::Lease& lease : batch.leases()) heartbeater.Untrack(lease.lease_id());
}

std::optional<v1::SimulationSpec> Worker::PrepareLease(const v1::Lease& lease, LeaseState& state,
                                                       std::vector<JobFile>* files,
                                                       uint64_t* batch_bytes,
                                                       const std::atomic<int>& others_running,
                                                       RunControl* control) {
  const std::string& name = JobName(lease);
  if (!config_.fault_crash_on_job_name.empty() && name == config_.fault_crash_on_job_name) {
    spdlog::critical("event=fault_injection_abort worker={} job={} name={}", worker_id_,
                     lease.job_id(), name);
    spdlog::default_logger()->flush();
    std::abort();
  }
  // A lease may have been cancelled or lost while the batch was being prepared.
  if (state.invalid.load()) {
    counters_.abandoned++;
    spdlog::warn("event=job_abandoned worker={} job={} lease={} reason=\"lost before start\"",
                 worker_id_, lease.job_id(), lease.lease_id());
    return std::nullopt;
  }
  if (state.cancel.load()) {
    Fail(lease, "cancelled by coordinator", /*retryable=*/false);
    return std::nullopt;
  }
  spdlog::info("event=job_started worker={} job={} lease={} attempt={} name={}", worker_id_,
               lease.job_id(), lease.lease_id(), lease.attempt(), name);
  control->on_progress = [&state](const v1::JobProgress& p) {
    // The coordinator refuses a fraction outside [0, 1] (and NaN) as INVALID_ARGUMENT.
    v1::JobProgress clamped = p;
    const double f = p.fraction();
    clamped.set_fraction(std::isfinite(f) ? std::clamp(f, 0.0, 1.0) : 0.0);
    state.SetProgress(clamped);
  };
  control->cancelled = [this, &state] {
    return state.cancel.load() || state.invalid.load() || PastDrainDeadline();
  };
  control->on_file = [files](JobFile f) { files->push_back(std::move(f)); };
  control->file_budget_bytes = config_.file_budget_bytes;
  control->log_context =
      absl::StrCat("worker=", worker_id_, " job=", lease.job_id(), " lease=", lease.lease_id());
  if (!config_.fault_stall_on_job_name.empty() && name == config_.fault_stall_on_job_name) {
    spdlog::warn("event=fault_injection_stall worker={} job={} name={}", worker_id_, lease.job_id(),
                 name);
    // In a batch it holds only once the members without that name have ended (they run on
    // and are reported meanwhile); holding, it holds every member still running (they advance
    // on this one thread) while their heartbeats go on, so their leases stay valid.
    control->on_progress = [report = control->on_progress, stop = control->cancelled,
                            &others_running](const v1::JobProgress& p) {
      report(p);
      if (others_running.load() > 0) return;
      while (!stop()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    };
  }
  // A bed compaction names its bed by hash: fetch, verify and merge it first (artifact_cache.h).
  absl::StatusOr<v1::SimulationSpec> spec = ResolveArtifacts(lease.spec(), *artifacts_);
  if (!spec.ok()) {
    const absl::StatusCode c = spec.status().code();
    const bool retryable = c == absl::StatusCode::kUnavailable ||
                           c == absl::StatusCode::kDeadlineExceeded ||
                           c == absl::StatusCode::kInternal;
    spdlog::warn("event=artifact_error worker={} job={} lease={} error=\"{}\"", worker_id_,
                 lease.job_id(), lease.lease_id(), spec.status().ToString());
    Fail(lease, spec.status().ToString(), retryable);
    return std::nullopt;
  }
  // Refuse before allocating anything: a spec over the limits, or one this worker's memory
  // cannot hold beside the batch's earlier members (another worker may: retryable).
  if (absl::Status fits =
          CheckSpecFitsWorker(*spec, runner_->Capabilities().device_memory_bytes(), batch_bytes);
      !fits.ok()) {
    spdlog::warn("event=job_refused worker={} job={} lease={} error=\"{}\"", worker_id_,
                 lease.job_id(), lease.lease_id(), fits.ToString());
    Fail(lease, fits.ToString(), /*retryable=*/absl::IsResourceExhausted(fits));
    return std::nullopt;
  }
  return *std::move(spec);
}

void Worker::ReportOutcome(const v1::Lease& lease, const LeaseState& state,
                           absl::StatusOr<v1::SimulationResult> result,
                           const std::vector<JobFile>& files, double wall_s) {
  if (state.invalid.load()) {
    counters_.abandoned++;
    spdlog::warn("event=job_abandoned worker={} job={} lease={} reason=\"lease no longer valid\"",
                 worker_id_, lease.job_id(), lease.lease_id());
    return;
  }
  if (result.ok()) {
    spdlog::info("event=job_finished worker={} job={} lease={} wall_s={:.3f} steps={}", worker_id_,
                 lease.job_id(), lease.lease_id(), wall_s, result->facts().steps());
    if (absl::Status upload = CheckResultForUpload(*result, config_.max_upload_bytes);
        !upload.ok()) {
      Fail(lease, upload.ToString(), /*retryable=*/false);  // the same spec gives the same bits
      return;
    }
    if (!files.empty() && !UploadFiles(lease, files) && !result->bed_sha256().empty()) {
      // A bed preparation's product is its file: without it the job has not succeeded.
      Fail(lease, "the bed file could not be stored in the coordinator", /*retryable=*/true);
      return;
    }
    Complete(lease, *std::move(result));
    return;
  }
  const absl::Status& status = result.status();
  spdlog::warn("event=job_error worker={} job={} lease={} wall_s={:.3f} error=\"{}\"", worker_id_,
               lease.job_id(), lease.lease_id(), wall_s, status.ToString());
  if (status.code() == absl::StatusCode::kCancelled) {
    if (state.cancel.load()) {
      Fail(lease, "cancelled by coordinator", /*retryable=*/false);
    } else if (ShutdownRequested()) {
      Fail(lease, "worker shutting down", /*retryable=*/true);
    } else {
      Fail(lease, status.ToString(), /*retryable=*/true);
    }
    return;
  }
  Fail(lease, status.ToString(), /*retryable=*/!IsPermanentSolverError(status.code()));
}

grpc::Status Worker::ReportWithRetry(const std::string& what, const std::string& lease_id,
                                     const std::function<grpc::Status()>& call) {
  Backoff backoff(milliseconds(100), milliseconds(5000), 0.2, SeedFrom(lease_id));
  const auto give_up = std::chrono::steady_clock::now() + config_.report_retry_budget;
  for (int attempt = 1;; ++attempt) {
    const grpc::Status status = call();
    if (status.ok() || !IsTransient(status.error_code())) return status;
    const milliseconds delay = backoff.Next();
    if (std::chrono::steady_clock::now() + delay >= give_up) {
      spdlog::error("event={}_gave_up worker={} lease={} attempts={} error=\"{}\"", what,
                    worker_id_, lease_id, attempt, status.error_message());
      return status;
    }
    spdlog::warn("event={}_retry worker={} lease={} attempt={} error=\"{}\" retry_in_ms={}", what,
                 worker_id_, lease_id, attempt, status.error_message(), delay.count());
    // Not interrupted by shutdown: a finished result is worth the wait.
    std::this_thread::sleep_for(delay);
  }
}

grpc::Status Worker::UploadFile(const v1::Lease& lease, const JobFile& file) {
  // Chunks as the coordinator's FetchArtifact sends them, well under gRPC's 4 MiB default.
  constexpr size_t kChunk = size_t{1} << 20;
  grpc::ClientContext context;
  net::PrepareContext(&context, config_.token, milliseconds(60000));
  v1::PutArtifactResponse response;
  std::unique_ptr<grpc::ClientWriterInterface<v1::PutJobArtifactChunk>> writer =
      stub_->PutJobArtifact(&context, &response);
  size_t offset = 0;
  do {
    v1::PutJobArtifactChunk chunk;
    if (offset == 0) {
      chunk.set_worker_id(worker_id_);
      chunk.set_lease_id(lease.lease_id());
      chunk.set_name(file.name);
      chunk.mutable_artifact()->set_kind(file.kind);
    }
    const size_t n = std::min(kChunk, file.bytes.size() - offset);
    chunk.mutable_artifact()->set_data(file.bytes.substr(offset, n));
    offset += n;
    if (!writer->Write(chunk)) break;  // the call failed; Finish says why
  } while (offset < file.bytes.size());
  writer->WritesDone();
  return writer->Finish();
}

bool Worker::UploadFiles(const v1::Lease& lease, const std::vector<JobFile>& files) {
  size_t bytes = 0;
  for (const JobFile& f : files) {
    const grpc::Status status =
        ReportWithRetry("upload", lease.lease_id(), [&] { return UploadFile(lease, f); });
    if (!status.ok()) {
      spdlog::error("event=job_files_incomplete worker={} job={} lease={} file={} error=\"{}\"",
                    worker_id_, lease.job_id(), lease.lease_id(), f.name, status.error_message());
      return false;
    }
    bytes += f.bytes.size();
  }
  spdlog::info("event=job_files_uploaded worker={} job={} lease={} files={} bytes={}", worker_id_,
               lease.job_id(), lease.lease_id(), files.size(), bytes);
  return true;
}

void Worker::Complete(const v1::Lease& lease, v1::SimulationResult result) {
  v1::CompleteJobRequest request;
  request.set_worker_id(worker_id_);
  request.set_lease_id(lease.lease_id());
  // Moved, not copied: a large result exists once in memory until gRPC serializes it.
  *request.mutable_result() = std::move(result);
  v1::CompleteJobResponse response;
  const grpc::Status status = ReportWithRetry("complete", lease.lease_id(), [&] {
    grpc::ClientContext context;
    net::PrepareContext(&context, config_.token, milliseconds(10000));
    return stub_->CompleteJob(&context, request, &response);
  });
  if (status.ok()) {
    counters_.completed++;
    spdlog::info("event=job_completed worker={} job={} lease={} recorded={}", worker_id_,
                 lease.job_id(), lease.lease_id(), response.recorded());
  } else if (!IsTransient(status.error_code()) && !IsAuthError(status.error_code())) {
    // The coordinator refused the result itself (e.g. too large): the job cannot succeed.
    Fail(lease, absl::StrCat("coordinator refused the result: ", status.error_message()), false);
  }
}

void Worker::Fail(const v1::Lease& lease, const std::string& error, bool retryable) {
  v1::FailJobRequest request;
  request.set_worker_id(worker_id_);
  request.set_lease_id(lease.lease_id());
  request.set_error(error);
  request.set_retryable(retryable);
  v1::FailJobResponse response;
  const grpc::Status status = ReportWithRetry("fail", lease.lease_id(), [&] {
    grpc::ClientContext context;
    net::PrepareContext(&context, config_.token, milliseconds(10000));
    return stub_->FailJob(&context, request, &response);
  });
  counters_.failed++;
  spdlog::info(
      "event=job_failed worker={} job={} lease={} retryable={} error=\"{}\" ok={} state={}",
      worker_id_, lease.job_id(), lease.lease_id(), retryable, error, status.ok(),
      v1::JobState_Name(response.state()));
}

}  // namespace bpmcal::worker
