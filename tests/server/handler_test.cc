// The gRPC handlers called directly (no server, no SQLite): the queue and the read side run on
// tests/server/memory_store.h, so faults a real database rarely shows (a corrupt stored result)
// and the admission preamble can be driven by hand. End-to-end handler tests: service_test.cc.
#include <memory>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "server/queue/clock.h"
#include "server/queue/job_queue.h"
#include "server/service/artifact_upload.h"
#include "server/service/calibration_service.h"
#include "server/service/worker_service.h"
#include "tests/server/memory_store.h"
#include "tests/testing/specs.h"

namespace bpmcal::server {
namespace {

constexpr int64_t kT0 = 1'700'000'000'000;

v1::SimulationSpec ValidSpec() { return test_util::OneParticleSpec(); }

class HandlerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto q = JobQueue::Create(&store_, &clock_, QueueOptions{});
    ASSERT_TRUE(q.ok()) << q.status();
    queue_ = std::move(*q);
    calibration_ = std::make_unique<CalibrationServiceImpl>(queue_.get(), &store_, &store_, &auth_,
                                                            &clock_, &inflight_);
    worker_ = std::make_unique<WorkerServiceImpl>(queue_.get(), &store_, &auth_, &inflight_);
  }

  // A job recorded directly in the store in state SUCCEEDED with `result_blob` as its result.
  void RecordSucceeded(const std::string& id, int64_t seq, const std::string& result_blob) {
    JobRecord j;
    j.id = id;
    j.seq = seq;
    j.state = v1::JOB_STATE_SUCCEEDED;
    j.created_ms = j.updated_ms = kT0;
    WriteBatch batch;
    batch.mutations.push_back(InsertJob{j, ValidSpec().SerializeAsString()});
    batch.mutations.push_back(InsertResult{id, id + "/lease", nullptr, result_blob, kT0});
    ASSERT_TRUE(store_.Submit(std::move(batch)).get().ok());
  }

  testing::MemoryStore store_;
  FakeClock clock_{kT0};
  TokenAuth auth_{"", ""};  // open roles: tokens are tested end to end in service_test.cc
  InflightRpcs inflight_;
  std::unique_ptr<JobQueue> queue_;
  std::unique_ptr<CalibrationServiceImpl> calibration_;
  std::unique_ptr<WorkerServiceImpl> worker_;
};

TEST_F(HandlerTest, SubmittedJobsAreListedAndFoundThroughTheReadStore) {
  grpc::ServerContext ctx;
  v1::SubmitSimulationRequest req;
  *req.mutable_spec() = ValidSpec();
  req.set_name("first");
  v1::SubmitSimulationResponse submitted;
  ASSERT_TRUE(calibration_->SubmitSimulation(&ctx, &req, &submitted).ok());
  req.set_name("second");
  v1::SubmitSimulationResponse second;
  ASSERT_TRUE(calibration_->SubmitSimulation(&ctx, &req, &second).ok());

  v1::ListJobsRequest list;
  v1::ListJobsResponse listed;
  ASSERT_TRUE(calibration_->ListJobs(&ctx, &list, &listed).ok());
  ASSERT_EQ(listed.jobs_size(), 2);
  EXPECT_EQ(listed.jobs(0).name(), "second");  // newest first
  EXPECT_EQ(listed.jobs(1).name(), "first");
  list.set_limit(1);
  v1::ListJobsResponse one;
  ASSERT_TRUE(calibration_->ListJobs(&ctx, &list, &one).ok());
  ASSERT_EQ(one.jobs_size(), 1);
  EXPECT_EQ(one.jobs(0).name(), "second");

  v1::GetJobRequest get;
  get.set_id(submitted.job().id());
  v1::GetJobResponse got;
  ASSERT_TRUE(calibration_->GetJob(&ctx, &get, &got).ok());
  EXPECT_EQ(got.job().state(), v1::JOB_STATE_QUEUED);
  get.set_id("no-such-job");
  const grpc::Status missing = calibration_->GetJob(&ctx, &get, &got);
  EXPECT_EQ(missing.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(missing.error_message(), "id: job 'no-such-job' not found");
}

TEST_F(HandlerTest, GetJobResultReturnsTheStoredResultAndReportsACorruptOne) {
  v1::SimulationResult result;
  result.mutable_facts()->set_steps(42);
  RecordSucceeded("good", 1, result.SerializeAsString());
  RecordSucceeded("bad", 2, std::string("\xff\xff\xff", 3));  // not a SimulationResult

  grpc::ServerContext ctx;
  v1::GetJobResultRequest req;
  v1::GetJobResultResponse resp;
  req.set_id("good");
  ASSERT_TRUE(calibration_->GetJobResult(&ctx, &req, &resp).ok());
  EXPECT_EQ(resp.result().facts().steps(), 42u);
  req.set_id("bad");
  const grpc::Status s = calibration_->GetJobResult(&ctx, &req, &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::DATA_LOSS);
  EXPECT_EQ(s.error_message(), "stored result of bad does not parse");
}

TEST_F(HandlerTest, EveryHandlerRefusesWhileShuttingDown) {
  inflight_.Close();
  grpc::ServerContext ctx;
  v1::GetJobRequest get;
  v1::GetJobResponse got;
  const grpc::Status a = calibration_->GetJob(&ctx, &get, &got);
  EXPECT_EQ(a.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(a.error_message(), "shutting down");
  v1::ListWorkersRequest lw;
  v1::ListWorkersResponse lwr;
  EXPECT_EQ(calibration_->ListWorkers(&ctx, &lw, &lwr).error_code(), grpc::StatusCode::UNAVAILABLE);
  v1::HeartbeatRequest hb;
  v1::HeartbeatResponse hbr;
  EXPECT_EQ(worker_->Heartbeat(&ctx, &hb, &hbr).error_code(), grpc::StatusCode::UNAVAILABLE);
}

v1::PutArtifactChunk Chunk(const std::string& data, const std::string& kind = "",
                           const std::string& sha = "") {
  v1::PutArtifactChunk c;
  c.set_data(data);
  c.set_kind(kind);
  c.set_sha256(sha);
  return c;
}

// SHA-256("abc"), the test vector of FIPS 180-2 appendix B.1.
constexpr char kAbcSha256[] = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";

TEST(ArtifactUploadTest, HashesTheBytesAcrossChunks) {
  EXPECT_EQ(Sha256Hex("abc"), kAbcSha256);
  ArtifactUpload upload;
  ASSERT_TRUE(upload.Add(Chunk("a", "bed", kAbcSha256)).ok());
  ASSERT_TRUE(upload.Add(Chunk("bc", "ignored-kind")).ok());
  absl::StatusOr<ArtifactUpload::Finished> done = upload.Finish();
  ASSERT_TRUE(done.ok()) << done.status();
  EXPECT_EQ(done->sha256, kAbcSha256);
  EXPECT_EQ(done->kind, "bed");
  EXPECT_EQ(*done->bytes, "abc");
}

TEST(ArtifactUploadTest, RefusesMismatchOversizeAndEmptyUploads) {
  ArtifactUpload mismatch;
  ASSERT_TRUE(mismatch.Add(Chunk("abd", "bed", kAbcSha256)).ok());
  absl::StatusOr<ArtifactUpload::Finished> m = mismatch.Finish();
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(
      m.status().message().rfind(
          absl::StrCat("sha256: mismatch, declared ", kAbcSha256, " but the data hash to "), 0),
      0u)
      << m.status();

  ArtifactUpload small(4);
  ASSERT_TRUE(small.Add(Chunk("abcd", "bed")).ok());  // exactly the limit
  absl::Status over = small.Add(Chunk("e"));
  EXPECT_EQ(over.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(over.message(), "data: artifact larger than 4 bytes");
  EXPECT_EQ(small.Finish().status().code(), absl::StatusCode::kResourceExhausted);

  ArtifactUpload empty;
  EXPECT_EQ(empty.Finish().status().message(), "stream: no chunks");

  ArtifactUpload no_kind;
  ASSERT_TRUE(no_kind.Add(Chunk("x")).ok());
  EXPECT_EQ(no_kind.Finish().status().message(), "kind: required");
}

}  // namespace
}  // namespace bpmcal::server
