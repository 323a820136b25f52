// The lease state machine (architecture.md principle 4) driven by a fake clock over an
// in-memory store. Every expected value follows from the rules in server/queue/job_queue.h;
// times are exact integers (ms), so comparisons are exact.
#include "server/queue/job_queue.h"

#include <chrono>
#include <thread>

#include "gtest/gtest.h"
#include "tests/server/memory_store.h"

namespace bpmcal::server {
namespace {

using testing::MemoryStore;

constexpr int64_t kT0 = 1'700'000'000'000;  // arbitrary Unix ms start
constexpr int64_t kLeaseMs = 1000;

class JobQueueTest : public ::testing::Test {
 protected:
  void SetUp() override { Recreate(); }

  void Recreate() {
    queue_.reset();
    QueueOptions o;
    o.lease_ms = kLeaseMs;
    o.default_max_attempts = 3;
    o.max_wait_ms = 5000;
    auto q = JobQueue::Create(&store_, &clock_, o);
    ASSERT_TRUE(q.ok()) << q.status();
    queue_ = std::move(*q);
  }

  std::string Register(const std::string& id, v1::Backend backend = v1::BACKEND_CPU,
                       uint64_t memory = 0, uint32_t max_batch = 16) {
    WorkerRecord w;
    w.id = id;
    w.capabilities.set_backend(backend);
    w.capabilities.set_max_batch(max_batch);
    w.capabilities.set_device_memory_bytes(memory);
    auto r = queue_->RegisterWorker(w);
    EXPECT_TRUE(r.ok()) << r.status();
    return r->id;
  }

  JobRecord Submit(uint32_t max_attempts = 0, v1::Backend backend = v1::BACKEND_UNSPECIFIED,
                   uint64_t memory = 0, std::string key = "") {
    NewJob j;
    j.name = "t";
    j.max_attempts = max_attempts;
    j.requirements.set_backend(backend);
    j.requirements.set_min_device_memory_bytes(memory);
    j.idempotency_key = std::move(key);
    j.spec_blob = "spec-bytes";
    auto r = queue_->Submit(std::move(j));
    EXPECT_TRUE(r.ok()) << r.status();
    return *r;
  }

  // Acquires exactly one job without waiting.
  LeaseGrant AcquireOne(const std::string& worker) {
    auto g = queue_->Acquire(worker, 1, 0);
    EXPECT_TRUE(g.ok()) << g.status();
    EXPECT_EQ(g->size(), 1u);
    return g->empty() ? LeaseGrant{} : (*g)[0];
  }

  size_t AcquireCount(const std::string& worker, uint32_t max_jobs = 10) {
    auto g = queue_->Acquire(worker, max_jobs, 0);
    EXPECT_TRUE(g.ok()) << g.status();
    return g->size();
  }

  bool Complete(const std::string& worker, const std::string& lease) {
    auto r = queue_->Complete(worker, lease, std::make_shared<v1::SimulationResult>());
    EXPECT_TRUE(r.ok()) << r.status();
    return r->recorded;
  }

  MemoryStore store_;
  FakeClock clock_{kT0};
  std::unique_ptr<JobQueue> queue_;
};

TEST_F(JobQueueTest, LeaseCompleteRecordsOnce) {
  Register("w1");
  JobRecord job = Submit();
  EXPECT_EQ(job.id, "job-000001");  // first seq of an empty store
  EXPECT_EQ(job.state, v1::JOB_STATE_QUEUED);
  LeaseGrant g = AcquireOne("w1");
  EXPECT_EQ(g.job.id, job.id);
  EXPECT_EQ(g.job.attempts, 1u);  // raised at acquire
  EXPECT_EQ(g.job.lease_expires_ms, kT0 + kLeaseMs);
  EXPECT_EQ(g.spec_blob, "spec-bytes");
  EXPECT_EQ(g.job.lease_id.rfind(job.id + "/", 0), 0u);  // "<job id>/<hex>"
  EXPECT_TRUE(Complete("w1", g.job.lease_id));
  EXPECT_EQ(store_.Job(job.id).state, v1::JOB_STATE_SUCCEEDED);
  // No heartbeat ever reported progress; a succeeded job is still 100 % done.
  EXPECT_EQ(store_.Job(job.id).progress.fraction(), 1.0);
  // Duplicate completion (a worker retrying after a lost reply): OK, not recorded again.
  EXPECT_FALSE(Complete("w1", g.job.lease_id));
  EXPECT_EQ(store_.ResultCount(job.id), 1);
  EXPECT_EQ(AcquireCount("w1"), 0u);
}

TEST_F(JobQueueTest, ExpiryRequeuesExactlyAtLeaseEnd) {
  Register("w1");
  Register("w2");
  JobRecord job = Submit();
  LeaseGrant first = AcquireOne("w1");
  clock_.AdvanceMs(kLeaseMs - 1);  // 1 ms before expiry: still leased
  EXPECT_EQ(queue_->ExpireLeases(), 0);
  clock_.AdvanceMs(1);  // expiry time reached (expires_ms <= now)
  EXPECT_EQ(queue_->ExpireLeases(), 1);
  JobRecord stored = store_.Job(job.id);
  EXPECT_EQ(stored.state, v1::JOB_STATE_QUEUED);
  EXPECT_EQ(stored.attempts, 1u);
  EXPECT_EQ(stored.error, "lease expired (worker w1)");
  // The late worker's completion is ignored; another worker re-runs the job.
  EXPECT_FALSE(Complete("w1", first.job.lease_id));
  EXPECT_EQ(store_.ResultCount(job.id), 0);
  LeaseGrant second = AcquireOne("w2");
  EXPECT_EQ(second.job.attempts, 2u);
  EXPECT_NE(second.job.lease_id, first.job.lease_id);
  EXPECT_TRUE(Complete("w2", second.job.lease_id));
  EXPECT_EQ(store_.ResultCount(job.id), 1);
}

TEST_F(JobQueueTest, HeartbeatRenewsAndCarriesProgress) {
  Register("w1");
  Submit();
  LeaseGrant g = AcquireOne("w1");
  clock_.AdvanceMs(800);
  v1::JobProgress p;
  p.set_fraction(0.25);
  auto hb = queue_->Heartbeat("w1", g.job.lease_id, p);
  ASSERT_TRUE(hb.ok());
  EXPECT_TRUE(hb->lease_valid);
  EXPECT_FALSE(hb->cancel);
  EXPECT_EQ(hb->expires_ms, kT0 + 800 + kLeaseMs);  // renewed from the heartbeat's time
  EXPECT_DOUBLE_EQ(store_.Job(g.job.id).progress.fraction(), 0.25);
  clock_.AdvanceMs(kLeaseMs - 1);  // t = 1799: the original lease (1000) is long past
  EXPECT_EQ(queue_->ExpireLeases(), 0);
  clock_.AdvanceMs(1);  // t = 1800 = renewed expiry
  EXPECT_EQ(queue_->ExpireLeases(), 1);
  hb = queue_->Heartbeat("w1", g.job.lease_id, p);
  ASSERT_TRUE(hb.ok());
  EXPECT_FALSE(hb->lease_valid);  // too late: the worker must abandon the job
}

TEST_F(JobQueueTest, HeartbeatFromAnotherWorkerIsNotValid) {
  Register("w1");
  Register("w2");
  Submit();
  LeaseGrant g = AcquireOne("w1");
  auto hb = queue_->Heartbeat("w2", g.job.lease_id, {});
  ASSERT_TRUE(hb.ok());
  EXPECT_FALSE(hb->lease_valid);
  EXPECT_EQ(store_.Job(g.job.id).lease_expires_ms, kT0 + kLeaseMs);  // unchanged
}

TEST_F(JobQueueTest, ExpiryAtMaxAttemptsFailsForGood) {
  Register("w1");
  JobRecord job = Submit(/*max_attempts=*/2);
  for (int attempt = 1; attempt <= 2; ++attempt) {
    LeaseGrant g = AcquireOne("w1");
    EXPECT_EQ(g.job.attempts, static_cast<uint32_t>(attempt));
    clock_.AdvanceMs(kLeaseMs);
    EXPECT_EQ(queue_->ExpireLeases(), 1);
  }
  JobRecord stored = store_.Job(job.id);
  EXPECT_EQ(stored.state, v1::JOB_STATE_FAILED);
  EXPECT_EQ(stored.attempts, 2u);
  EXPECT_EQ(stored.error, "lease expired (worker w1)");
  EXPECT_EQ(AcquireCount("w1"), 0u);  // a poison job cannot loop
}

TEST_F(JobQueueTest, ExpiryIsNoticedByTheNextOperationWithoutTheTicker) {
  Register("w1");
  Submit(/*max_attempts=*/1);
  LeaseGrant g = AcquireOne("w1");
  clock_.AdvanceMs(kLeaseMs);  // nobody called ExpireLeases()
  auto r = queue_->Complete("w1", g.job.lease_id, std::make_shared<v1::SimulationResult>());
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->recorded);
  EXPECT_EQ(r->state, v1::JOB_STATE_FAILED);  // attempts 1 == max 1
}

TEST_F(JobQueueTest, FailRetryableRequeuesUntilMaxAttempts) {
  Register("w1");
  JobRecord job = Submit(/*max_attempts=*/2);
  LeaseGrant g = AcquireOne("w1");
  auto s = queue_->Fail("w1", g.job.lease_id, "worker crashed", /*retryable=*/true);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(*s, v1::JOB_STATE_QUEUED);  // attempts 1 < 2
  g = AcquireOne("w1");
  s = queue_->Fail("w1", g.job.lease_id, "worker crashed again", true);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(*s, v1::JOB_STATE_FAILED);  // attempts 2 == 2
  EXPECT_EQ(store_.Job(job.id).error, "worker crashed again");
  // Retried FailJob with the same (now stale) lease: OK, reports the current state.
  s = queue_->Fail("w1", g.job.lease_id, "dup", true);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(*s, v1::JOB_STATE_FAILED);
}

TEST_F(JobQueueTest, FailNonRetryableFailsAtFirstAttempt) {
  Register("w1");
  JobRecord job = Submit(/*max_attempts=*/3);
  LeaseGrant g = AcquireOne("w1");
  auto s = queue_->Fail("w1", g.job.lease_id, "diverged at step 12", false);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(*s, v1::JOB_STATE_FAILED);
  EXPECT_EQ(store_.Job(job.id).attempts, 1u);
}

TEST_F(JobQueueTest, CancelQueuedJobIsImmediate) {
  Register("w1");
  JobRecord job = Submit();
  auto c = queue_->Cancel(job.id);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->state, v1::JOB_STATE_CANCELLED);
  EXPECT_EQ(AcquireCount("w1"), 0u);
  EXPECT_EQ(queue_->Cancel("job-999999").status().code(), absl::StatusCode::kNotFound);
}

TEST_F(JobQueueTest, CancelLeasedJobReachesWorkerThroughHeartbeat) {
  Register("w1");
  JobRecord job = Submit();
  LeaseGrant g = AcquireOne("w1");
  auto c = queue_->Cancel(job.id);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->state, v1::JOB_STATE_LEASED);
  EXPECT_TRUE(c->cancel_requested);
  auto hb = queue_->Heartbeat("w1", g.job.lease_id, {});
  ASSERT_TRUE(hb.ok());
  EXPECT_TRUE(hb->lease_valid);
  EXPECT_TRUE(hb->cancel);
  // The worker stops and reports; retryable or not, the job ends CANCELLED.
  auto s = queue_->Fail("w1", g.job.lease_id, "cancelled", /*retryable=*/true);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(*s, v1::JOB_STATE_CANCELLED);
  EXPECT_EQ(AcquireCount("w1"), 0u);
}

TEST_F(JobQueueTest, CompletionOfCancelRequestedJobEndsCancelled) {
  Register("w1");
  JobRecord job = Submit();
  LeaseGrant g = AcquireOne("w1");
  ASSERT_TRUE(queue_->Cancel(job.id).ok());
  auto r = queue_->Complete("w1", g.job.lease_id, std::make_shared<v1::SimulationResult>());
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->recorded);
  EXPECT_EQ(r->state, v1::JOB_STATE_CANCELLED);
  EXPECT_EQ(store_.ResultCount(job.id), 0);
}

TEST_F(JobQueueTest, MatchesBackendAndMemory) {
  Register("cpu", v1::BACKEND_CPU, 0);
  Register("gpu", v1::BACKEND_CUDA, 80ull << 30);
  JobRecord cuda_job = Submit(0, v1::BACKEND_CUDA);
  JobRecord big_job = Submit(0, v1::BACKEND_UNSPECIFIED, 40ull << 30);
  JobRecord any_job = Submit();
  // The CPU worker can run only the job without requirements (backend any, memory 0).
  auto g = queue_->Acquire("cpu", 10, 0);
  ASSERT_TRUE(g.ok());
  ASSERT_EQ(g->size(), 1u);
  EXPECT_EQ((*g)[0].job.id, any_job.id);
  // The GPU worker gets the other two, oldest first.
  g = queue_->Acquire("gpu", 10, 0);
  ASSERT_TRUE(g.ok());
  ASSERT_EQ(g->size(), 2u);
  EXPECT_EQ((*g)[0].job.id, cuda_job.id);
  EXPECT_EQ((*g)[1].job.id, big_job.id);
}

TEST_F(JobQueueTest, AcquireHandsOutAtMostMaxJobsInFifoOrder) {
  Register("w1");
  for (int i = 0; i < 5; ++i) Submit();
  auto g = queue_->Acquire("w1", 3, 0);
  ASSERT_TRUE(g.ok());
  ASSERT_EQ(g->size(), 3u);
  EXPECT_EQ((*g)[0].job.id, "job-000001");
  EXPECT_EQ((*g)[2].job.id, "job-000003");
  EXPECT_EQ(AcquireCount("w1"), 2u);  // the remaining two
}

TEST_F(JobQueueTest, AcquireNeverExceedsTheDeclaredBatch) {
  Register("small", v1::BACKEND_CPU, 0, /*max_batch=*/2);
  for (int i = 0; i < 5; ++i) Submit();
  EXPECT_EQ(AcquireCount("small", /*max_jobs=*/10), 2u);  // min(10, max_batch 2)
}

TEST_F(JobQueueTest, UnknownWorkerIsNotFound) {
  Submit();
  EXPECT_EQ(queue_->Acquire("ghost", 1, 0).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(JobQueueTest, IdempotencyKeyReturnsTheFirstJob) {
  JobRecord a = Submit(0, v1::BACKEND_UNSPECIFIED, 0, "key-1");
  JobRecord b = Submit(0, v1::BACKEND_UNSPECIFIED, 0, "key-1");
  JobRecord c = Submit(0, v1::BACKEND_UNSPECIFIED, 0, "key-2");
  EXPECT_EQ(a.id, b.id);
  EXPECT_NE(a.id, c.id);
  Recreate();  // also across a restart (key looked up in the store)
  EXPECT_EQ(Submit(0, v1::BACKEND_UNSPECIFIED, 0, "key-1").id, a.id);
}

TEST_F(JobQueueTest, LeasesSurviveRestartAndStillExpire) {
  Register("w1");
  JobRecord job = Submit();
  LeaseGrant g = AcquireOne("w1");
  Recreate();                                             // coordinator restart on the same store
  auto hb = queue_->Heartbeat("w1", g.job.lease_id, {});  // the worker kept running
  ASSERT_TRUE(hb.ok());
  EXPECT_TRUE(hb->lease_valid);
  Recreate();
  clock_.AdvanceMs(kLeaseMs);  // renewed at kT0, so it expires at kT0 + lease
  EXPECT_EQ(queue_->ExpireLeases(), 1);
  EXPECT_EQ(store_.Job(job.id).state, v1::JOB_STATE_QUEUED);
  // After a restart the spec is not in memory: read back from the store.
  EXPECT_EQ(AcquireOne("w1").spec_blob, "spec-bytes");
  EXPECT_EQ(Submit().id, "job-000002");  // seq continues after a restart
}

TEST_F(JobQueueTest, FailedCommitLeavesMemoryAsTheStore) {
  Register("w1");
  store_.FailNextWrite();
  NewJob j;
  j.spec_blob = "x";
  EXPECT_EQ(queue_->Submit(j).status().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(AcquireCount("w1"), 0u);  // the job that was not stored is not handed out
  JobRecord job = Submit();
  // A lease is answered before its commit (its spec is in memory). If that commit fails the
  // database still says QUEUED, and the worker's completion is recorded exactly once anyway.
  store_.FailNextWrite();
  LeaseGrant g = AcquireOne("w1");
  EXPECT_EQ(store_.Job(job.id).state, v1::JOB_STATE_QUEUED);
  EXPECT_TRUE(Complete("w1", g.job.lease_id));
  EXPECT_EQ(store_.Job(job.id).state, v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(store_.ResultCount(job.id), 1);
}

TEST_F(JobQueueTest, LongPollWakesWhenAJobArrives) {
  Register("w1");
  const auto start = std::chrono::steady_clock::now();
  std::thread submitter([this] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    Submit();
  });
  auto g = queue_->Acquire("w1", 1, /*wait_ms=*/4000);
  submitter.join();
  const auto waited = std::chrono::steady_clock::now() - start;
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->size(), 1u);
  // Woken by the submission (~50 ms), far before the 4 s bound; 2 s leaves room for a
  // loaded 2-core CI machine.
  EXPECT_LT(waited, std::chrono::seconds(2));
}

TEST_F(JobQueueTest, LongPollTimesOutEmptyAndShutdownWakesIt) {
  Register("w1");
  auto g = queue_->Acquire("w1", 1, /*wait_ms=*/30);
  ASSERT_TRUE(g.ok());
  EXPECT_TRUE(g->empty());
  std::thread stopper([this] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    queue_->Shutdown();
  });
  const auto start = std::chrono::steady_clock::now();
  g = queue_->Acquire("w1", 1, 4000);
  stopper.join();
  ASSERT_TRUE(g.ok());
  EXPECT_TRUE(g->empty());
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
}

TEST_F(JobQueueTest, ListWorkersShowsLeasesAndLiveness) {
  Register("w1");
  Register("w2");
  JobRecord job = Submit();
  AcquireOne("w1");
  clock_.AdvanceMs(kLeaseMs + 1);  // w2 silent for longer than a lease period
  auto hb = queue_->Heartbeat("w1", "job-000001/0", {});  // touches w1 only (stale lease)
  ASSERT_TRUE(hb.ok());
  std::vector<WorkerView> workers = queue_->ListWorkers();
  ASSERT_EQ(workers.size(), 2u);
  EXPECT_EQ(workers[0].worker.id, "w1");
  EXPECT_TRUE(workers[0].alive);
  EXPECT_FALSE(workers[1].alive);
  // The lease of w1 expired at kT0 + lease (the heartbeat above ran expiry first).
  EXPECT_TRUE(workers[0].job_ids.empty());
  EXPECT_EQ(store_.Job(job.id).state, v1::JOB_STATE_QUEUED);
}

TEST_F(JobQueueTest, UnregisteredWorkerIsStoppedAtOnceUntilItRegistersAgain) {
  Register("w1");
  ASSERT_TRUE(queue_->UnregisterWorker("w1").ok());
  // No time has passed: by silence it would still be alive; the goodbye makes it stopped.
  std::vector<WorkerView> workers = queue_->ListWorkers();
  ASSERT_EQ(workers.size(), 1u);
  EXPECT_FALSE(workers[0].alive);
  EXPECT_TRUE(workers[0].stopped);
  Register("w1");
  workers = queue_->ListWorkers();
  EXPECT_TRUE(workers[0].alive);
  EXPECT_FALSE(workers[0].stopped);
  EXPECT_EQ(queue_->UnregisterWorker("nobody").code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace bpmcal::server
