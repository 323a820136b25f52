#include "server/service/worker_service.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "absl/strings/str_cat.h"
#include "common/formats/result_checks.h"
#include "server/service/admission.h"
#include "server/service/artifact_upload.h"
#include "server/service/status_map.h"
#include "server/service/validate.h"
#include "spdlog/spdlog.h"

namespace bpmcal::server {
namespace {

// Upper bound of jobs one AcquireJob hands out, whatever max_batch a worker claims.
constexpr uint32_t kMaxJobsPerAcquire = 1024;
// Answer a long poll this long before the caller's deadline so the empty reply arrives in time.
constexpr int64_t kDeadlineMarginMs = 50;
constexpr size_t kMaxErrorLength = 16384;

absl::Status Invalid(const std::string& msg) { return absl::InvalidArgumentError(msg); }

absl::Status CheckLeaseId(const std::string& lease_id) {
  if (lease_id.empty()) return Invalid("lease_id: required");
  if (lease_id.size() > 256) return Invalid("lease_id: longer than 256 characters");
  return absl::OkStatus();
}

}  // namespace

grpc::Status WorkerServiceImpl::RegisterWorker(grpc::ServerContext* ctx,
                                               const v1::RegisterWorkerRequest* req,
                                               v1::RegisterWorkerResponse* resp) {
  Admission admit(inflight_, *auth_, *ctx, Role::kWorker);
  if (!admit.ok()) return admit.status();
  BPMCAL_RETURN_IF_ERROR(CheckKnownEnums(*req));
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(req->worker_id(), "worker_id", false));
  if (req->hostname().size() > 256) return ToGrpcStatus(Invalid("hostname: longer than 256"));
  if (!req->has_capabilities()) return ToGrpcStatus(Invalid("capabilities: required"));
  const v1::Backend backend = req->capabilities().backend();
  if (backend != v1::BACKEND_CPU && backend != v1::BACKEND_CUDA) {
    return ToGrpcStatus(Invalid("capabilities.backend: must be BACKEND_CPU or BACKEND_CUDA"));
  }
  WorkerRecord w;
  w.id = req->worker_id();
  w.hostname = req->hostname();
  w.capabilities = req->capabilities();
  if (w.capabilities.max_batch() == 0) w.capabilities.set_max_batch(1);  // proto: >= 1
  absl::StatusOr<WorkerRecord> registered = queue_->RegisterWorker(std::move(w));
  BPMCAL_RETURN_IF_ERROR(registered.status());
  const int64_t lease_ms = queue_->options().lease_ms;
  resp->set_worker_id(registered->id);
  resp->set_lease_seconds(static_cast<uint32_t>((lease_ms + 999) / 1000));
  resp->set_lease_ms(static_cast<uint64_t>(lease_ms));
  resp->set_heartbeat_interval_ms(static_cast<uint32_t>(queue_->options().heartbeat_ms));
  return grpc::Status::OK;
}

grpc::Status WorkerServiceImpl::UnregisterWorker(grpc::ServerContext* ctx,
                                                 const v1::UnregisterWorkerRequest* req,
                                                 v1::UnregisterWorkerResponse* /*resp*/) {
  InflightRpcs::Scope inflight(inflight_);
  if (!inflight.admitted()) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "shutting down");
  BPMCAL_RETURN_IF_ERROR(auth_->Check(*ctx, Role::kWorker));
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(req->worker_id(), "worker_id", true));
  BPMCAL_RETURN_IF_ERROR(queue_->UnregisterWorker(req->worker_id()));
  return grpc::Status::OK;
}

grpc::Status WorkerServiceImpl::AcquireJob(grpc::ServerContext* ctx,
                                           const v1::AcquireJobRequest* req,
                                           v1::AcquireJobResponse* resp) {
  Admission admit(inflight_, *auth_, *ctx, Role::kWorker);
  if (!admit.ok()) return admit.status();
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(req->worker_id(), "worker_id", true));
  int64_t wait_ms = req->wait_ms();
  const auto deadline = ctx->deadline();
  if (deadline != std::chrono::system_clock::time_point::max()) {
    const int64_t left = std::chrono::duration_cast<std::chrono::milliseconds>(
                             deadline - std::chrono::system_clock::now())
                             .count();
    wait_ms = std::clamp<int64_t>(left - kDeadlineMarginMs, 0, wait_ms);
  }
  const uint32_t max_jobs = std::clamp<uint32_t>(req->max_jobs(), 1, kMaxJobsPerAcquire);
  absl::StatusOr<std::vector<LeaseGrant>> grants =
      queue_->Acquire(req->worker_id(), max_jobs, wait_ms);
  BPMCAL_RETURN_IF_ERROR(grants.status());
  for (const LeaseGrant& g : *grants) {
    v1::Lease* lease = resp->add_leases();
    lease->set_job_id(g.job.id);
    lease->set_lease_id(g.job.lease_id);
    lease->set_attempt(g.job.attempts);
    lease->set_expires_unix_ms(g.job.lease_expires_ms);
    lease->set_job_name(g.job.name);
    if (!lease->mutable_spec()->ParseFromString(g.spec_blob)) {
      return ToGrpcStatus(
          absl::DataLossError(absl::StrCat("stored spec of ", g.job.id, " does not parse")));
    }
  }
  return grpc::Status::OK;
}

grpc::Status WorkerServiceImpl::Heartbeat(grpc::ServerContext* ctx, const v1::HeartbeatRequest* req,
                                          v1::HeartbeatResponse* resp) {
  Admission admit(inflight_, *auth_, *ctx, Role::kWorker);
  if (!admit.ok()) return admit.status();
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(req->worker_id(), "worker_id", true));
  BPMCAL_RETURN_IF_ERROR(CheckLeaseId(req->lease_id()));
  const double f = req->progress().fraction();
  if (!std::isfinite(f) || f < 0 || f > 1) {
    return ToGrpcStatus(Invalid(absl::StrCat("progress.fraction: must be in [0, 1], got ", f)));
  }
  absl::StatusOr<HeartbeatReply> reply =
      queue_->Heartbeat(req->worker_id(), req->lease_id(), req->progress());
  BPMCAL_RETURN_IF_ERROR(reply.status());
  resp->set_lease_valid(reply->lease_valid);
  resp->set_cancel(reply->cancel);
  resp->set_expires_unix_ms(reply->expires_ms);
  return grpc::Status::OK;
}

grpc::Status WorkerServiceImpl::CompleteJob(grpc::ServerContext* ctx,
                                            const v1::CompleteJobRequest* req,
                                            v1::CompleteJobResponse* resp) {
  Admission admit(inflight_, *auth_, *ctx, Role::kWorker);
  if (!admit.ok()) return admit.status();
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(req->worker_id(), "worker_id", true));
  BPMCAL_RETURN_IF_ERROR(CheckLeaseId(req->lease_id()));
  if (!req->has_result()) return ToGrpcStatus(Invalid("result: required"));
  BPMCAL_RETURN_IF_ERROR(CheckKnownEnums(req->result()));
  // Issue 7 item 5: a non-finite number is never stored as SUCCEEDED; the job fails for good
  // with the field named (the same spec gives the same bits), and the worker is told why.
  if (absl::Status finite = CheckResultFinite(req->result()); !finite.ok()) {
    BPMCAL_RETURN_IF_ERROR(
        queue_->Fail(req->worker_id(), req->lease_id(), std::string(finite.message()), false)
            .status());
    return ToGrpcStatus(finite);
  }
  auto result = std::make_shared<v1::SimulationResult>(req->result());
  absl::StatusOr<CompleteReply> reply =
      queue_->Complete(req->worker_id(), req->lease_id(), std::move(result));
  BPMCAL_RETURN_IF_ERROR(reply.status());
  resp->set_recorded(reply->recorded);
  return grpc::Status::OK;
}

grpc::Status WorkerServiceImpl::FailJob(grpc::ServerContext* ctx, const v1::FailJobRequest* req,
                                        v1::FailJobResponse* resp) {
  Admission admit(inflight_, *auth_, *ctx, Role::kWorker);
  if (!admit.ok()) return admit.status();
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(req->worker_id(), "worker_id", true));
  BPMCAL_RETURN_IF_ERROR(CheckLeaseId(req->lease_id()));
  if (req->error().empty()) return ToGrpcStatus(Invalid("error: required (say why it failed)"));
  absl::StatusOr<v1::JobState> state = queue_->Fail(
      req->worker_id(), req->lease_id(), req->error().substr(0, kMaxErrorLength), req->retryable());
  BPMCAL_RETURN_IF_ERROR(state.status());
  resp->set_state(*state);
  return grpc::Status::OK;
}

grpc::Status WorkerServiceImpl::FetchArtifact(grpc::ServerContext* ctx,
                                              const v1::FetchArtifactRequest* req,
                                              grpc::ServerWriter<v1::ArtifactChunk>* writer) {
  Admission admit(inflight_, *auth_, *ctx, Role::kWorker);
  if (!admit.ok()) return admit.status();
  return StreamArtifact(reads_, req->sha256(), writer);
}

grpc::Status WorkerServiceImpl::PutJobArtifact(grpc::ServerContext* ctx,
                                               grpc::ServerReader<v1::PutJobArtifactChunk>* reader,
                                               v1::PutArtifactResponse* resp) {
  Admission admit(inflight_, *auth_, *ctx, Role::kWorker);
  if (!admit.ok()) return admit.status();
  if (artifacts_ == nullptr || clock_ == nullptr) {
    return grpc::Status(grpc::StatusCode::UNIMPLEMENTED, "job artifacts are not stored here");
  }
  v1::PutJobArtifactChunk chunk;
  if (!reader->Read(&chunk)) return ToGrpcStatus(Invalid("stream: no chunks"));
  const std::string worker_id = chunk.worker_id(), lease_id = chunk.lease_id(), name = chunk.name();
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(worker_id, "worker_id", true));
  BPMCAL_RETURN_IF_ERROR(CheckLeaseId(lease_id));
  BPMCAL_RETURN_IF_ERROR(CheckJobArtifactName(name));
  // Before the bytes: a worker that lost its lease should not send megabytes for nothing.
  absl::StatusOr<std::string> job_id = queue_->LiveLeaseJob(worker_id, lease_id);
  BPMCAL_RETURN_IF_ERROR(job_id.status());
  ArtifactUpload upload;
  do {
    BPMCAL_RETURN_IF_ERROR(upload.Add(chunk.artifact()));
  } while (reader->Read(&chunk));
  absl::StatusOr<ArtifactUpload::Finished> done = upload.Finish();
  BPMCAL_RETURN_IF_ERROR(done.status());
  const size_t size = done->bytes->size();
  BPMCAL_RETURN_IF_ERROR(artifacts_->Put(*job_id, lease_id, name, done->sha256, done->kind,
                                         std::move(done->bytes), clock_->NowMs()));
  spdlog::debug("event=job_artifact_stored job={} lease={} name={} artifact={} bytes={}", *job_id,
                lease_id, name, done->sha256, size);
  resp->set_sha256(done->sha256);
  resp->set_size_bytes(size);
  return grpc::Status::OK;
}

}  // namespace bpmcal::server
