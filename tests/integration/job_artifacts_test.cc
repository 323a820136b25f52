// Job artifacts (a job's files, e.g. VTK snapshots) against a real coordinator, the test acting
// as the worker over gRPC: uploads are tied to the caller's live lease, names are checked, and
// a job lists only the files of the attempt whose result was recorded. (The whole path with a
// real worker and the CLI: tests/deploy/vtk_fetch_test.py.)
#include "tests/integration/fixture.h"

namespace bpmcal::itest {
namespace {

using std::chrono::seconds;

class JobArtifactsTest : public ServiceTest {
 protected:
  void Register(const std::string& id) {
    v1::RegisterWorkerRequest req;
    req.set_worker_id(id);
    req.mutable_capabilities()->set_backend(v1::BACKEND_CPU);
    req.mutable_capabilities()->set_max_batch(1);
    v1::RegisterWorkerResponse resp;
    grpc::ClientContext ctx;
    Authorize(&ctx, "");
    ASSERT_TRUE(clients_->worker->RegisterWorker(&ctx, req, &resp).ok());
  }
  std::string Acquire(const std::string& worker) {
    v1::AcquireJobRequest req;
    req.set_worker_id(worker);
    req.set_max_jobs(1);
    req.set_wait_ms(1000);
    v1::AcquireJobResponse resp;
    grpc::ClientContext ctx;
    Authorize(&ctx, "");
    EXPECT_TRUE(clients_->worker->AcquireJob(&ctx, req, &resp).ok());
    return resp.leases_size() == 1 ? resp.leases(0).lease_id() : "";
  }
  // One PutJobArtifact call of `bytes` in two chunks.
  grpc::Status Put(const std::string& worker, const std::string& lease, const std::string& name,
                   const std::string& bytes) {
    grpc::ClientContext ctx;
    Authorize(&ctx, "");
    v1::PutArtifactResponse resp;
    auto writer = clients_->worker->PutJobArtifact(&ctx, &resp);
    v1::PutJobArtifactChunk first;
    first.set_worker_id(worker);
    first.set_lease_id(lease);
    first.set_name(name);
    first.mutable_artifact()->set_kind("vtk");
    first.mutable_artifact()->set_data(bytes.substr(0, 1));
    v1::PutJobArtifactChunk rest;
    rest.mutable_artifact()->set_data(bytes.substr(1));
    if (writer->Write(first)) writer->Write(rest);
    writer->WritesDone();
    grpc::Status s = writer->Finish();
    if (s.ok()) EXPECT_EQ(resp.size_bytes(), bytes.size());
    return s;
  }
  v1::ListJobArtifactsResponse List(const std::string& job, grpc::Status* status) {
    v1::ListJobArtifactsRequest req;
    req.set_job_id(job);
    v1::ListJobArtifactsResponse resp;
    grpc::ClientContext ctx;
    Authorize(&ctx, "");
    *status = clients_->calibration->ListJobArtifacts(&ctx, req, &resp);
    return resp;
  }
  std::string Fetch(const std::string& sha256) {
    v1::FetchArtifactRequest req;
    req.set_sha256(sha256);
    grpc::ClientContext ctx;
    Authorize(&ctx, "");
    auto reader = clients_->calibration->FetchArtifact(&ctx, req);
    std::string bytes;
    v1::ArtifactChunk chunk;
    while (reader->Read(&chunk)) bytes += chunk.data();
    EXPECT_TRUE(reader->Finish().ok());
    return bytes;
  }
};

TEST_F(JobArtifactsTest, UploadsNeedTheLiveLeaseAndOnlyTheRecordedAttemptsFilesAreListed) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());  // leases of 1.5 s (kFastLeases)
  ASSERT_NO_FATAL_FAILURE(Register("fake:1"));
  ASSERT_NO_FATAL_FAILURE(Register("fake:2"));
  const std::string job = Submit(*clients_->calibration, TinySpec("files", 10), "files");
  const std::string l1 = Acquire("fake:1");
  ASSERT_FALSE(l1.empty());

  // Refusals: a name that could leave the output folder or is not a VTK file, another
  // worker's lease, a lease that does not exist.
  EXPECT_EQ(Put("fake:1", l1, "vtk/../x.vtp", "abc").error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(Put("fake:1", l1, "curve.csv", "abc").error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(Put("fake:1", l1, "vtk/.hidden", "abc").error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(Put("fake:2", l1, "vtk/a.vtp", "abc").error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(Put("fake:1", job + "/0000", "vtk/a.vtp", "abc").error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM job_artifacts"), 0);

  // Attempt 1 uploads a file, then goes silent: its lease expires and the job is queued again.
  ASSERT_TRUE(Put("fake:1", l1, "vtk/a.vtp", "first attempt").ok());
  EXPECT_EQ(Count("SELECT COUNT(*) FROM job_artifacts"), 1);
  ASSERT_TRUE(Eventually(
      [&] { return GetJob(*clients_->calibration, job).state() == v1::JOB_STATE_QUEUED; },
      seconds(30)));
  EXPECT_EQ(Put("fake:1", l1, "vtk/a.vtp", "late").error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);

  // Attempt 2 uploads two files (one replaced by a second upload of the same name), completes.
  const std::string l2 = Acquire("fake:2");
  ASSERT_FALSE(l2.empty());
  ASSERT_TRUE(Put("fake:2", l2, "vtk/b.vtp", "draft").ok());
  ASSERT_TRUE(Put("fake:2", l2, "vtk/b.vtp", "second attempt").ok());
  ASSERT_TRUE(Put("fake:2", l2, "vtk/c.pvd", "index").ok());
  grpc::Status status;
  EXPECT_EQ(List(job, &status).artifacts_size(), 0) << "nothing listed before the result";
  EXPECT_TRUE(status.ok());
  {
    v1::CompleteJobRequest req;
    req.set_worker_id("fake:2");
    req.set_lease_id(l2);
    req.mutable_result()->mutable_facts()->set_steps(10);
    v1::CompleteJobResponse resp;
    grpc::ClientContext ctx;
    Authorize(&ctx, "");
    ASSERT_TRUE(clients_->worker->CompleteJob(&ctx, req, &resp).ok());
    ASSERT_TRUE(resp.recorded());
  }
  const v1::ListJobArtifactsResponse files = List(job, &status);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_EQ(files.artifacts_size(), 2);
  EXPECT_EQ(files.artifacts(0).name(), "vtk/b.vtp");
  EXPECT_EQ(files.artifacts(0).kind(), "vtk");
  EXPECT_EQ(files.artifacts(0).size_bytes(), std::string("second attempt").size());
  EXPECT_EQ(Fetch(files.artifacts(0).sha256()), "second attempt");
  EXPECT_EQ(files.artifacts(1).name(), "vtk/c.pvd");
  EXPECT_EQ(Fetch(files.artifacts(1).sha256()), "index");
  // Attempt 1's link stays in the table (keyed by its lease) but is never listed.
  EXPECT_EQ(Count("SELECT COUNT(*) FROM job_artifacts"), 3);

  List("job-999999", &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
}

}  // namespace
}  // namespace bpmcal::itest
