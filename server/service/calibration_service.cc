#include "server/service/calibration_service.h"

#include <memory>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/formats/bed_file.h"
#include "server/service/admission.h"
#include "server/service/convert.h"
#include "server/service/status_map.h"
#include "server/service/validate.h"
#include "spdlog/spdlog.h"

namespace bpmcal::server {
namespace {

// ListJobs limits (service.proto): default 100, max 10000.
constexpr uint32_t kDefaultListLimit = 100;
constexpr uint32_t kMaxListLimit = 10000;
constexpr size_t kMaxNameLength = 256;

}  // namespace

absl::StatusOr<v1::SimulationSpec> CalibrationServiceImpl::WithBed(const v1::SimulationSpec& spec) {
  if (spec.bed_sha256().empty()) return spec;
  if (absl::Status s = CheckSha256(spec.bed_sha256(), "spec.bed_sha256"); !s.ok()) return s;
  absl::StatusOr<std::optional<Artifact>> art = reads_->GetArtifact(spec.bed_sha256());
  if (!art.ok()) return art.status();
  if (!art->has_value()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "spec.bed_sha256: no artifact ", spec.bed_sha256(), " (upload the bed file first)"));
  }
  absl::StatusOr<v1::Bed> bed = ParseBedFile((*art)->bytes, "spec.bed_sha256");
  if (!bed.ok()) return absl::InvalidArgumentError(bed.status().message());
  absl::StatusOr<v1::SimulationSpec> merged = MergeBed(spec, *bed, spec.bed_sha256());
  if (!merged.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("spec.", merged.status().message()));
  }
  return merged;
}

absl::StatusOr<JobRecord> CalibrationServiceImpl::LoadJob(const std::string& id) {
  if (absl::Status s = CheckIdentifier(id, "id", true); !s.ok()) return s;
  absl::StatusOr<std::optional<JobRecord>> job = reads_->FindJob(id);
  if (!job.ok()) return job.status();
  if (!job->has_value()) return absl::NotFoundError(absl::StrCat("id: job '", id, "' not found"));
  return **job;
}

grpc::Status CalibrationServiceImpl::SubmitSimulation(grpc::ServerContext* ctx,
                                                      const v1::SubmitSimulationRequest* req,
                                                      v1::SubmitSimulationResponse* resp) {
  Admission admit(inflight_, *auth_, *ctx, Role::kClient);
  if (!admit.ok()) return admit.status();
  BPMCAL_RETURN_IF_ERROR(CheckKnownEnums(*req));
  if (!req->has_spec()) return ToGrpcStatus(absl::InvalidArgumentError("spec: required"));
  // A compaction of a stored bed is validated as the worker will run it: merged with the bed.
  absl::StatusOr<v1::SimulationSpec> runnable = WithBed(req->spec());
  BPMCAL_RETURN_IF_ERROR(runnable.status());
  BPMCAL_RETURN_IF_ERROR(ValidateSimulationSpec(*runnable, "spec."));
  if (req->name().size() > kMaxNameLength) {
    return ToGrpcStatus(absl::InvalidArgumentError("name: longer than 256 characters"));
  }
  if (req->idempotency_key().size() > kMaxNameLength) {
    return ToGrpcStatus(absl::InvalidArgumentError("idempotency_key: longer than 256 characters"));
  }
  NewJob job;
  job.name = req->name();
  job.requirements = req->requirements();
  job.max_attempts = req->max_attempts();
  job.idempotency_key = req->idempotency_key();
  job.spec_blob = req->spec().SerializeAsString();
  absl::StatusOr<JobRecord> created = queue_->Submit(std::move(job));
  BPMCAL_RETURN_IF_ERROR(created.status());
  *resp->mutable_job() = ToProto(*created);
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::GetJob(grpc::ServerContext* ctx, const v1::GetJobRequest* req,
                                            v1::GetJobResponse* resp) {
  Admission admit(inflight_, *auth_, *ctx, Role::kClient);
  if (!admit.ok()) return admit.status();
  absl::StatusOr<JobRecord> job = LoadJob(req->id());
  BPMCAL_RETURN_IF_ERROR(job.status());
  *resp->mutable_job() = ToProto(*job);
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::ListJobs(grpc::ServerContext* ctx,
                                              const v1::ListJobsRequest* req,
                                              v1::ListJobsResponse* resp) {
  Admission admit(inflight_, *auth_, *ctx, Role::kClient);
  if (!admit.ok()) return admit.status();
  BPMCAL_RETURN_IF_ERROR(CheckKnownEnums(*req));
  if (req->limit() > kMaxListLimit) {
    return ToGrpcStatus(absl::InvalidArgumentError(
        absl::StrCat("limit: must be <= ", kMaxListLimit, ", got ", req->limit())));
  }
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(req->campaign_id(), "campaign_id", false));
  JobFilter filter;
  filter.state = req->state();
  filter.campaign_id = req->campaign_id();
  filter.limit = req->limit() ? req->limit() : kDefaultListLimit;
  absl::StatusOr<std::vector<JobRecord>> jobs = reads_->ListJobs(filter);
  BPMCAL_RETURN_IF_ERROR(jobs.status());
  for (const JobRecord& j : *jobs) *resp->add_jobs() = ToProto(j);
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::GetJobResult(grpc::ServerContext* ctx,
                                                  const v1::GetJobResultRequest* req,
                                                  v1::GetJobResultResponse* resp) {
  Admission admit(inflight_, *auth_, *ctx, Role::kClient);
  if (!admit.ok()) return admit.status();
  absl::StatusOr<JobRecord> job = LoadJob(req->id());
  BPMCAL_RETURN_IF_ERROR(job.status());
  *resp->mutable_job() = ToProto(*job);
  if (job->state != v1::JOB_STATE_SUCCEEDED) return grpc::Status::OK;
  absl::StatusOr<StoredResult> result = reads_->GetResult(job->id);
  BPMCAL_RETURN_IF_ERROR(result.status());
  if (!resp->mutable_result()->ParseFromString(result->result_blob)) {
    return ToGrpcStatus(
        absl::DataLossError(absl::StrCat("stored result of ", job->id, " does not parse")));
  }
  absl::StatusOr<std::string> spec = writes_->LoadSpec(job->id);
  BPMCAL_RETURN_IF_ERROR(spec.status());
  if (!resp->mutable_spec()->ParseFromString(*spec)) {
    return ToGrpcStatus(
        absl::DataLossError(absl::StrCat("stored spec of ", job->id, " does not parse")));
  }
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::CancelJob(grpc::ServerContext* ctx,
                                               const v1::CancelJobRequest* req,
                                               v1::CancelJobResponse* resp) {
  Admission admit(inflight_, *auth_, *ctx, Role::kClient);
  if (!admit.ok()) return admit.status();
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(req->id(), "id", true));
  absl::StatusOr<JobRecord> job = queue_->Cancel(req->id());
  BPMCAL_RETURN_IF_ERROR(job.status());
  *resp->mutable_job() = ToProto(*job);
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::ListWorkers(grpc::ServerContext* ctx,
                                                 const v1::ListWorkersRequest*,
                                                 v1::ListWorkersResponse* resp) {
  Admission admit(inflight_, *auth_, *ctx, Role::kClient);
  if (!admit.ok()) return admit.status();
  for (const WorkerView& w : queue_->ListWorkers()) *resp->add_workers() = ToProto(w);
  return grpc::Status::OK;
}

namespace {

// Answering before the client has sent its whole stream makes gRPC reset the stream under the
// client's writes: it sees a failed Write and often CANCELLED instead of the reason (issue 7
// item 9). So a refused upload is read to its end (discarding the data, at most
// kMaxArtifactBytes more), then answered with the status.
grpc::Status RefuseUpload(grpc::ServerReader<v1::PutArtifactChunk>* reader,
                          const grpc::Status& status) {
  v1::PutArtifactChunk chunk;
  size_t drained = 0;
  while (drained <= kMaxArtifactBytes && reader->Read(&chunk)) drained += chunk.ByteSizeLong();
  return status;
}

}  // namespace

grpc::Status CalibrationServiceImpl::PutArtifact(grpc::ServerContext* ctx,
                                                 grpc::ServerReader<v1::PutArtifactChunk>* reader,
                                                 v1::PutArtifactResponse* resp) {
  Admission admit(inflight_, *auth_, *ctx, Role::kClient);
  if (!admit.ok()) {
    // Shutting down: answer at once. A refused token: read the stream out first (see above).
    if (admit.status().error_code() == grpc::StatusCode::UNAVAILABLE) return admit.status();
    return RefuseUpload(reader, admit.status());
  }
  ArtifactUpload upload;
  v1::PutArtifactChunk chunk;
  while (reader->Read(&chunk)) {
    if (absl::Status added = upload.Add(chunk); !added.ok()) {
      return RefuseUpload(reader, ToGrpcStatus(added));
    }
  }
  absl::StatusOr<ArtifactUpload::Finished> done = upload.Finish();
  BPMCAL_RETURN_IF_ERROR(done.status());
  const std::string actual = done->sha256, kind = done->kind;
  const size_t size = done->bytes->size();
  WriteBatch batch;
  batch.mutations.push_back(InsertArtifact{actual, kind, std::move(done->bytes), clock_->NowMs()});
  BPMCAL_RETURN_IF_ERROR(writes_->Submit(std::move(batch)).get());
  spdlog::info("event=artifact_stored artifact={} kind={} bytes={}", actual, kind, size);
  resp->set_sha256(actual);
  resp->set_size_bytes(size);
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::ListJobArtifacts(grpc::ServerContext* ctx,
                                                      const v1::ListJobArtifactsRequest* req,
                                                      v1::ListJobArtifactsResponse* resp) {
  Admission admit(inflight_, *auth_, *ctx, Role::kClient);
  if (!admit.ok()) return admit.status();
  absl::StatusOr<JobRecord> job = LoadJob(req->job_id());
  BPMCAL_RETURN_IF_ERROR(job.status());
  if (artifacts_ == nullptr) {
    return grpc::Status(grpc::StatusCode::UNIMPLEMENTED, "job artifacts are not stored here");
  }
  if (job->state != v1::JOB_STATE_SUCCEEDED) return grpc::Status::OK;
  absl::StatusOr<std::vector<JobArtifactRecord>> files = artifacts_->ListRecorded(job->id);
  BPMCAL_RETURN_IF_ERROR(files.status());
  for (const JobArtifactRecord& f : *files) {
    v1::JobArtifact* a = resp->add_artifacts();
    a->set_name(f.name);
    a->set_kind(f.kind);
    a->set_sha256(f.sha256);
    a->set_size_bytes(static_cast<uint64_t>(f.size_bytes));
  }
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::FetchArtifact(grpc::ServerContext* ctx,
                                                   const v1::FetchArtifactRequest* req,
                                                   grpc::ServerWriter<v1::ArtifactChunk>* writer) {
  Admission admit(inflight_, *auth_, *ctx, Role::kClient);
  if (!admit.ok()) return admit.status();
  return StreamArtifact(reads_, req->sha256(), writer);
}

}  // namespace bpmcal::server
