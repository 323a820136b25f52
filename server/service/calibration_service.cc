#include "server/service/calibration_service.h"

#include <openssl/evp.h>

#include <memory>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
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

std::string Hex(const unsigned char* p, unsigned n) {
  std::string out;
  for (unsigned i = 0; i < n; ++i) absl::StrAppendFormat(&out, "%02x", p[i]);
  return out;
}

}  // namespace

absl::StatusOr<JobRecord> CalibrationServiceImpl::LoadJob(const std::string& id) {
  if (absl::Status s = CheckIdentifier(id, "id", true); !s.ok()) return s;
  absl::StatusOr<std::optional<JobRecord>> job = store_->FindJob(id);
  if (!job.ok()) return job.status();
  if (!job->has_value()) return absl::NotFoundError(absl::StrCat("id: job '", id, "' not found"));
  return **job;
}

grpc::Status CalibrationServiceImpl::SubmitSimulation(grpc::ServerContext* ctx,
                                                      const v1::SubmitSimulationRequest* req,
                                                      v1::SubmitSimulationResponse* resp) {
  InflightRpcs::Scope inflight(inflight_);
  if (!inflight.admitted()) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "shutting down");
  BPMCAL_RETURN_IF_ERROR(auth_->Check(*ctx, Role::kClient));
  BPMCAL_RETURN_IF_ERROR(CheckKnownEnums(*req));
  if (!req->has_spec()) return ToGrpcStatus(absl::InvalidArgumentError("spec: required"));
  BPMCAL_RETURN_IF_ERROR(ValidateSimulationSpec(req->spec(), "spec."));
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
  InflightRpcs::Scope inflight(inflight_);
  if (!inflight.admitted()) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "shutting down");
  BPMCAL_RETURN_IF_ERROR(auth_->Check(*ctx, Role::kClient));
  absl::StatusOr<JobRecord> job = LoadJob(req->id());
  BPMCAL_RETURN_IF_ERROR(job.status());
  *resp->mutable_job() = ToProto(*job);
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::ListJobs(grpc::ServerContext* ctx,
                                              const v1::ListJobsRequest* req,
                                              v1::ListJobsResponse* resp) {
  InflightRpcs::Scope inflight(inflight_);
  if (!inflight.admitted()) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "shutting down");
  BPMCAL_RETURN_IF_ERROR(auth_->Check(*ctx, Role::kClient));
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
  absl::StatusOr<std::vector<JobRecord>> jobs = store_->ListJobs(filter);
  BPMCAL_RETURN_IF_ERROR(jobs.status());
  for (const JobRecord& j : *jobs) *resp->add_jobs() = ToProto(j);
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::GetJobResult(grpc::ServerContext* ctx,
                                                  const v1::GetJobResultRequest* req,
                                                  v1::GetJobResultResponse* resp) {
  InflightRpcs::Scope inflight(inflight_);
  if (!inflight.admitted()) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "shutting down");
  BPMCAL_RETURN_IF_ERROR(auth_->Check(*ctx, Role::kClient));
  absl::StatusOr<JobRecord> job = LoadJob(req->id());
  BPMCAL_RETURN_IF_ERROR(job.status());
  *resp->mutable_job() = ToProto(*job);
  if (job->state != v1::JOB_STATE_SUCCEEDED) return grpc::Status::OK;
  absl::StatusOr<StoredResult> result = store_->GetResult(job->id);
  BPMCAL_RETURN_IF_ERROR(result.status());
  if (!resp->mutable_result()->ParseFromString(result->result_blob)) {
    return ToGrpcStatus(
        absl::DataLossError(absl::StrCat("stored result of ", job->id, " does not parse")));
  }
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::CancelJob(grpc::ServerContext* ctx,
                                               const v1::CancelJobRequest* req,
                                               v1::CancelJobResponse* resp) {
  InflightRpcs::Scope inflight(inflight_);
  if (!inflight.admitted()) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "shutting down");
  BPMCAL_RETURN_IF_ERROR(auth_->Check(*ctx, Role::kClient));
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(req->id(), "id", true));
  absl::StatusOr<JobRecord> job = queue_->Cancel(req->id());
  BPMCAL_RETURN_IF_ERROR(job.status());
  *resp->mutable_job() = ToProto(*job);
  return grpc::Status::OK;
}

grpc::Status CalibrationServiceImpl::ListWorkers(grpc::ServerContext* ctx,
                                                 const v1::ListWorkersRequest*,
                                                 v1::ListWorkersResponse* resp) {
  InflightRpcs::Scope inflight(inflight_);
  if (!inflight.admitted()) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "shutting down");
  BPMCAL_RETURN_IF_ERROR(auth_->Check(*ctx, Role::kClient));
  for (const WorkerView& w : queue_->ListWorkers()) *resp->add_workers() = ToProto(w);
  return grpc::Status::OK;
}

namespace {

// Answering before the client has sent its whole stream makes gRPC reset the stream under the
// client's writes: it sees a failed Write and often CANCELLED instead of the reason (issue 7
// item 9). So a refused upload is read to its end (discarding the data, at most
// kMaxArtifactBytes more), then answered with the status.
grpc::Status RefuseUpload(grpc::ServerReader<v1::PutArtifactChunk>* reader,
                          const absl::Status& status) {
  v1::PutArtifactChunk chunk;
  size_t drained = 0;
  while (drained <= kMaxArtifactBytes && reader->Read(&chunk)) drained += chunk.ByteSizeLong();
  return ToGrpcStatus(status);
}

}  // namespace

grpc::Status CalibrationServiceImpl::PutArtifact(grpc::ServerContext* ctx,
                                                 grpc::ServerReader<v1::PutArtifactChunk>* reader,
                                                 v1::PutArtifactResponse* resp) {
  InflightRpcs::Scope inflight(inflight_);
  if (!inflight.admitted()) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "shutting down");
  if (absl::Status a = auth_->Check(*ctx, Role::kClient); !a.ok()) return RefuseUpload(reader, a);
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> sha(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  if (!sha || EVP_DigestInit_ex(sha.get(), EVP_sha256(), nullptr) != 1) {
    return ToGrpcStatus(absl::InternalError("SHA-256 unavailable"));
  }
  auto bytes = std::make_shared<std::string>();
  std::string kind, expected;
  v1::PutArtifactChunk chunk;
  bool first = true;
  while (reader->Read(&chunk)) {
    if (first) {
      kind = chunk.kind();
      expected = chunk.sha256();
      first = false;
      if (absl::Status k = CheckIdentifier(kind, "kind", true); !k.ok()) {
        return RefuseUpload(reader, k);
      }
    }
    if (bytes->size() + chunk.data().size() > kMaxArtifactBytes) {
      return RefuseUpload(reader, absl::ResourceExhaustedError(absl::StrCat(
                                      "data: artifact larger than ", kMaxArtifactBytes, " bytes")));
    }
    EVP_DigestUpdate(sha.get(), chunk.data().data(), chunk.data().size());
    bytes->append(chunk.data());
  }
  if (first) return ToGrpcStatus(absl::InvalidArgumentError("stream: no chunks"));
  BPMCAL_RETURN_IF_ERROR(CheckIdentifier(kind, "kind", true));
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned digest_len = 0;
  EVP_DigestFinal_ex(sha.get(), digest, &digest_len);
  const std::string actual = Hex(digest, digest_len);
  if (!expected.empty()) {
    BPMCAL_RETURN_IF_ERROR(CheckSha256(expected, "sha256"));
    if (expected != actual) {
      return ToGrpcStatus(absl::InvalidArgumentError(
          absl::StrCat("sha256: mismatch, declared ", expected, " but the data hash to ", actual)));
    }
  }
  const size_t size = bytes->size();
  WriteBatch batch;
  batch.mutations.push_back(InsertArtifact{actual, kind, std::move(bytes), clock_->NowMs()});
  BPMCAL_RETURN_IF_ERROR(store_->Submit(std::move(batch)).get());
  spdlog::info("artifact={} kind={} bytes={} stored", actual, kind, size);
  resp->set_sha256(actual);
  resp->set_size_bytes(size);
  return grpc::Status::OK;
}

}  // namespace bpmcal::server
