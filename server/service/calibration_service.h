// CalibrationService (CLI -> coordinator): thin handlers that admit the call (admission.h),
// validate the request, call the queue / read store and translate the answer. No SQL here:
// reads go through ReadStore (read_store.h) and writes through the queue or JobStore::Submit, so
// handlers run against tests/server/memory_store.h as well as SqliteStore.
// Thread-safe; every pointer must outlive the service.
#pragma once

#include "bpmcal/v1/service.grpc.pb.h"
#include "server/campaign/engine.h"
#include "server/queue/job_queue.h"
#include "server/service/artifact_stream.h"
#include "server/service/artifact_upload.h"
#include "server/service/auth.h"
#include "server/service/inflight.h"
#include "server/store/job_artifact_store.h"
#include "server/store/job_store.h"
#include "server/store/read_store.h"

namespace bpmcal::server {

class CalibrationServiceImpl final : public v1::CalibrationService::Service {
 public:
  // `campaigns` may be null (then the campaign RPCs answer UNIMPLEMENTED), so may `artifacts`
  // (then ListJobArtifacts does).
  CalibrationServiceImpl(JobQueue* queue, JobStore* writes, ReadStore* reads, const TokenAuth* auth,
                         const Clock* clock, InflightRpcs* inflight,
                         campaign::CampaignEngine* campaigns = nullptr,
                         JobArtifactStore* artifacts = nullptr)
      : queue_(queue),
        writes_(writes),
        reads_(reads),
        auth_(auth),
        clock_(clock),
        inflight_(inflight),
        campaigns_(campaigns),
        artifacts_(artifacts) {}

  grpc::Status SubmitSimulation(grpc::ServerContext* ctx, const v1::SubmitSimulationRequest* req,
                                v1::SubmitSimulationResponse* resp) override;
  grpc::Status GetJob(grpc::ServerContext* ctx, const v1::GetJobRequest* req,
                      v1::GetJobResponse* resp) override;
  grpc::Status ListJobs(grpc::ServerContext* ctx, const v1::ListJobsRequest* req,
                        v1::ListJobsResponse* resp) override;
  grpc::Status GetJobResult(grpc::ServerContext* ctx, const v1::GetJobResultRequest* req,
                            v1::GetJobResultResponse* resp) override;
  grpc::Status CancelJob(grpc::ServerContext* ctx, const v1::CancelJobRequest* req,
                         v1::CancelJobResponse* resp) override;
  grpc::Status ListWorkers(grpc::ServerContext* ctx, const v1::ListWorkersRequest* req,
                           v1::ListWorkersResponse* resp) override;
  grpc::Status PutArtifact(grpc::ServerContext* ctx,
                           grpc::ServerReader<v1::PutArtifactChunk>* reader,
                           v1::PutArtifactResponse* resp) override;
  // The files of a SUCCEEDED job's recorded attempt (empty for any other state); NOT_FOUND for
  // an unknown job.
  grpc::Status ListJobArtifacts(grpc::ServerContext* ctx, const v1::ListJobArtifactsRequest* req,
                                v1::ListJobArtifactsResponse* resp) override;
  // StreamArtifact (artifact_stream.h), client role.
  grpc::Status FetchArtifact(grpc::ServerContext* ctx, const v1::FetchArtifactRequest* req,
                             grpc::ServerWriter<v1::ArtifactChunk>* writer) override;

  // Campaigns: server/service/campaign_service.cc (UNAVAILABLE without an engine).
  grpc::Status CreateCampaign(grpc::ServerContext* ctx, const v1::CreateCampaignRequest* req,
                              v1::CreateCampaignResponse* resp) override;
  grpc::Status GetCampaign(grpc::ServerContext* ctx, const v1::GetCampaignRequest* req,
                           v1::GetCampaignResponse* resp) override;
  grpc::Status ListCampaigns(grpc::ServerContext* ctx, const v1::ListCampaignsRequest* req,
                             v1::ListCampaignsResponse* resp) override;
  grpc::Status WatchCampaign(grpc::ServerContext* ctx, const v1::WatchCampaignRequest* req,
                             grpc::ServerWriter<v1::CampaignEvent>* writer) override;
  grpc::Status PauseCampaign(grpc::ServerContext* ctx, const v1::PauseCampaignRequest* req,
                             v1::PauseCampaignResponse* resp) override;
  grpc::Status ResumeCampaign(grpc::ServerContext* ctx, const v1::ResumeCampaignRequest* req,
                              v1::ResumeCampaignResponse* resp) override;
  grpc::Status CancelCampaign(grpc::ServerContext* ctx, const v1::CancelCampaignRequest* req,
                              v1::CancelCampaignResponse* resp) override;
  grpc::Status ListTrials(grpc::ServerContext* ctx, const v1::ListTrialsRequest* req,
                          v1::ListTrialsResponse* resp) override;
  grpc::Status GetTrial(grpc::ServerContext* ctx, const v1::GetTrialRequest* req,
                        v1::GetTrialResponse* resp) override;

 private:
  // `spec` merged with the bed it names (bed_sha256) from the artifact store, for validation;
  // unchanged without one. FAILED_PRECONDITION when the artifact is missing, INVALID_ARGUMENT
  // when it is not a loadable bed or the spec cannot take it.
  absl::StatusOr<v1::SimulationSpec> WithBed(const v1::SimulationSpec& spec);
  absl::StatusOr<JobRecord> LoadJob(const std::string& id);

  JobQueue* const queue_;
  JobStore* const writes_;
  ReadStore* const reads_;
  const TokenAuth* const auth_;
  const Clock* const clock_;
  InflightRpcs* const inflight_;
  campaign::CampaignEngine* const campaigns_;
  JobArtifactStore* const artifacts_;
};

}  // namespace bpmcal::server
