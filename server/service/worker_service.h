// WorkerService (bpmcal-worker -> coordinator): thin handlers over JobQueue; worker role.
// Thread-safe; `queue`, `reads` and `auth` must outlive the service.
#pragma once

#include "bpmcal/v1/service.grpc.pb.h"
#include "server/queue/clock.h"
#include "server/queue/job_queue.h"
#include "server/service/artifact_stream.h"
#include "server/service/auth.h"
#include "server/service/inflight.h"
#include "server/store/job_artifact_store.h"
#include "server/store/read_store.h"

namespace bpmcal::server {

class WorkerServiceImpl final : public v1::WorkerService::Service {
 public:
  // `artifacts` and `clock` may be null together (then PutJobArtifact answers UNIMPLEMENTED).
  WorkerServiceImpl(JobQueue* queue, ReadStore* reads, const TokenAuth* auth,
                    InflightRpcs* inflight, JobArtifactStore* artifacts = nullptr,
                    const Clock* clock = nullptr)
      : queue_(queue),
        reads_(reads),
        auth_(auth),
        inflight_(inflight),
        artifacts_(artifacts),
        clock_(clock) {}

  grpc::Status RegisterWorker(grpc::ServerContext* ctx, const v1::RegisterWorkerRequest* req,
                              v1::RegisterWorkerResponse* resp) override;
  // Long poll: waits up to min(wait_ms, --max-wait-ms, the call's deadline - 50 ms).
  grpc::Status AcquireJob(grpc::ServerContext* ctx, const v1::AcquireJobRequest* req,
                          v1::AcquireJobResponse* resp) override;
  grpc::Status Heartbeat(grpc::ServerContext* ctx, const v1::HeartbeatRequest* req,
                         v1::HeartbeatResponse* resp) override;
  grpc::Status CompleteJob(grpc::ServerContext* ctx, const v1::CompleteJobRequest* req,
                           v1::CompleteJobResponse* resp) override;
  grpc::Status FailJob(grpc::ServerContext* ctx, const v1::FailJobRequest* req,
                       v1::FailJobResponse* resp) override;
  grpc::Status FetchArtifact(grpc::ServerContext* ctx, const v1::FetchArtifactRequest* req,
                             grpc::ServerWriter<v1::ArtifactChunk>* writer) override;
  // One file of a job, from the worker holding its live lease (checked at the first chunk:
  // FAILED_PRECONDITION otherwise), before CompleteJob. Name rule: CheckJobArtifactName; size
  // and hash rules: ArtifactUpload; all of a lease's files together: kMaxJobArtifactBytes.
  grpc::Status PutJobArtifact(grpc::ServerContext* ctx,
                              grpc::ServerReader<v1::PutJobArtifactChunk>* reader,
                              v1::PutArtifactResponse* resp) override;
  // A clean exit (JobQueue::UnregisterWorker). NOT_FOUND for an unknown worker.
  grpc::Status UnregisterWorker(grpc::ServerContext* ctx, const v1::UnregisterWorkerRequest* req,
                                v1::UnregisterWorkerResponse* resp) override;

 private:
  JobQueue* const queue_;
  ReadStore* const reads_;
  const TokenAuth* const auth_;
  InflightRpcs* const inflight_;
  JobArtifactStore* const artifacts_;
  const Clock* const clock_;
};

}  // namespace bpmcal::server
