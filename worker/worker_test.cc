// The worker's loop against an in-process fake coordinator and a fake JobRunner: completion
// retries keyed by lease id, divergence, cancel, lost lease, drain on shutdown, batches,
// reconnect, refused token. Real processes against the real coordinator: tests/integration.
#include "worker/worker.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <deque>
#include <limits>
#include <new>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"

namespace bpmcal::worker {
namespace {

using std::chrono::milliseconds;

struct FailCall {
  std::string lease_id, error;
  bool retryable;
};

class FakeCoordinator final : public v1::WorkerService::Service {
 public:
  grpc::Status RegisterWorker(grpc::ServerContext*, const v1::RegisterWorkerRequest* req,
                              v1::RegisterWorkerResponse* resp) override {
    std::lock_guard<std::mutex> lock(mu);
    ++registrations;
    if (refuse_token) return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "no token");
    if (refuse_id) return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "worker_id: bad");
    max_batch_seen = req->capabilities().max_batch();
    resp->set_worker_id(req->worker_id());
    resp->set_lease_seconds(2);
    resp->set_heartbeat_interval_ms(20);
    return grpc::Status::OK;
  }
  grpc::Status AcquireJob(grpc::ServerContext*, const v1::AcquireJobRequest*,
                          v1::AcquireJobResponse* resp) override {
    {
      std::lock_guard<std::mutex> lock(mu);
      if (acquire_unavailable > 0) {
        --acquire_unavailable;
        return grpc::Status(grpc::StatusCode::UNAVAILABLE, "coordinator restarting");
      }
      if (!batches.empty()) {
        for (auto& lease : batches.front()) *resp->add_leases() = lease;
        batches.pop_front();
        return grpc::Status::OK;
      }
    }
    std::this_thread::sleep_for(milliseconds(20));  // a short "long poll"
    return grpc::Status::OK;
  }
  grpc::Status Heartbeat(grpc::ServerContext*, const v1::HeartbeatRequest* req,
                         v1::HeartbeatResponse* resp) override {
    std::lock_guard<std::mutex> lock(mu);
    heartbeats[req->lease_id()]++;
    last_progress[req->lease_id()] = req->progress();
    resp->set_cancel(cancel.count(req->lease_id()) > 0);
    resp->set_lease_valid(invalid.count(req->lease_id()) == 0);
    return grpc::Status::OK;
  }
  grpc::Status CompleteJob(grpc::ServerContext*, const v1::CompleteJobRequest* req,
                           v1::CompleteJobResponse* resp) override {
    std::lock_guard<std::mutex> lock(mu);
    complete_calls.push_back(req->lease_id());
    if (complete_too_large) {
      return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED, "result over the limit");
    }
    if (complete_unavailable > 0) {
      --complete_unavailable;
      return grpc::Status(grpc::StatusCode::UNAVAILABLE, "try again");
    }
    resp->set_recorded(true);
    completed_steps.push_back(req->result().facts().steps());
    return grpc::Status::OK;
  }
  grpc::Status FailJob(grpc::ServerContext*, const v1::FailJobRequest* req,
                       v1::FailJobResponse* resp) override {
    std::lock_guard<std::mutex> lock(mu);
    fails.push_back({req->lease_id(), req->error(), req->retryable()});
    resp->set_state(req->retryable() ? v1::JOB_STATE_QUEUED : v1::JOB_STATE_FAILED);
    return grpc::Status::OK;
  }

  grpc::Status UnregisterWorker(grpc::ServerContext*, const v1::UnregisterWorkerRequest* req,
                                v1::UnregisterWorkerResponse*) override {
    std::lock_guard<std::mutex> lock(mu);
    unregistered.push_back(req->worker_id());
    return grpc::Status::OK;
  }

  void AddBatch(std::vector<std::string> names) {
    std::vector<v1::Lease> batch;
    for (auto& name : names) {
      v1::Lease lease;
      lease.set_job_id(absl::StrCat("J", next_id));
      lease.set_lease_id(absl::StrCat("L", next_id++));
      lease.set_attempt(1);
      lease.set_job_name(name);
      lease.mutable_spec()->mutable_scenario()->set_name(name);
      batch.push_back(lease);
    }
    std::lock_guard<std::mutex> lock(mu);
    batches.push_back(batch);
  }

  std::mutex mu;
  int next_id = 1;
  std::deque<std::vector<v1::Lease>> batches;
  std::set<std::string> cancel, invalid;
  int complete_unavailable = 0, acquire_unavailable = 0, registrations = 0;
  bool refuse_token = false;
  bool refuse_id = false;
  bool complete_too_large = false;
  uint32_t max_batch_seen = 0;
  std::map<std::string, int> heartbeats;
  std::map<std::string, v1::JobProgress> last_progress;
  std::vector<std::string> complete_calls;
  std::vector<uint64_t> completed_steps;
  std::vector<FailCall> fails;
  std::vector<std::string> unregistered;  // UnregisterWorker calls, by worker id
};

// Behaviour by job name: "ok" runs 5 steps of 20 ms; "diverge" returns ABORTED; "long" runs
// until cancelled (at most 20 s); "oom" throws std::bad_alloc out of RunBatch (an allocation
// that failed); "large" and "infinite" return a ~3 MB and a non-finite result. The members of
// a batch run one after the other, each with its own control; batch_sizes records each call.
class FakeRunner final : public JobRunner {
 public:
  v1::Capabilities Capabilities() const override {
    v1::Capabilities caps;
    caps.set_backend(v1::BACKEND_CPU);
    caps.set_threads(1);
    caps.set_device_memory_bytes(memory_bytes);
    caps.set_max_batch(suggested_batch);
    return caps;
  }
  using JobRunner::RunBatch;
  void RunBatch(const std::vector<v1::SimulationSpec>& specs,
                const std::vector<RunControl>& controls,
                const MemberOutcomeSink& on_outcome) override {
    {
      std::lock_guard<std::mutex> lock(mu);
      batch_sizes.push_back(specs.size());
    }
    for (std::size_t k = 0; k < specs.size(); ++k) on_outcome(k, RunOne(specs[k], controls[k]));
  }
  absl::StatusOr<v1::SimulationResult> RunOne(const v1::SimulationSpec& spec,
                                              const RunControl& control) {
    started++;
    const std::string& name = spec.scenario().name();
    if (name == "diverge") {
      return absl::AbortedError("diverged at step 3: non-finite position of particle 1");
    }
    if (name == "oom") throw std::bad_alloc();
    if (name == "waits") {  // runs until waits_until() holds (polled every 5 ms, at most 10 s)
      for (int i = 0; i < 2000 && !waited; ++i) {
        waited = waits_until && waits_until();
        if (!waited) std::this_thread::sleep_for(milliseconds(5));
      }
    }
    const int steps = name == "long" ? 1000 : 5;
    for (int i = 1; i <= steps; ++i) {
      std::this_thread::sleep_for(milliseconds(20));
      v1::JobProgress p;
      p.set_fraction(static_cast<double>(i) / steps);
      p.set_steps(i);
      control.on_progress(p);
      if (control.cancelled()) return absl::CancelledError(absl::StrCat("cancelled at step ", i));
    }
    v1::SimulationResult result;
    result.mutable_facts()->set_steps(steps);
    if (name == "large") {  // 20 samples x 1000 particles x ~155 B: ~3 MB serialized
      for (int t = 0; t < 20; ++t) {
        v1::StateSample* sample = result.add_states();
        sample->set_time_s(t);
        for (int i = 0; i < 1000; ++i) {
          v1::ParticleState* p = sample->add_particles();
          p->set_index(i);
          for (v1::Vec3* v : {p->mutable_position_m(), p->mutable_velocity_m_s(),
                              p->mutable_angular_velocity_rad_s(), p->mutable_force_n(),
                              p->mutable_moment_n_m()}) {
            v->set_x(0.1 + i);
            v->set_y(0.2 + t);
            v->set_z(0.3);
          }
        }
      }
    }
    if (name == "infinite") {
      result.add_curve()->set_piston_force_n(1.0);
      result.add_curve()->set_piston_force_n(std::numeric_limits<double>::infinity());
    }
    return result;
  }
  std::vector<std::size_t> BatchSizes() {
    std::lock_guard<std::mutex> lock(mu);
    return batch_sizes;
  }
  std::mutex mu;
  std::vector<std::size_t> batch_sizes;  // guarded by mu
  std::atomic<int> started{0};
  uint64_t memory_bytes = 0;          // Capabilities.device_memory_bytes; 0 = unknown
  uint32_t suggested_batch = 0;       // Capabilities.max_batch (the backend's default batch)
  std::function<bool()> waits_until;  // what a "waits" job waits for (on the runner thread)
  std::atomic<bool> waited{false};    // a "waits" job saw waits_until() hold
};

class WorkerTest : public ::testing::Test {
 protected:
  void SetUp() override { StartServer(-1); }
  // max_receive_bytes < 0: gRPC's default limit.
  void StartServer(int max_receive_bytes) {
    grpc::ServerBuilder builder;
    int port = 0;
    if (max_receive_bytes >= 0) builder.SetMaxReceiveMessageSize(max_receive_bytes);
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(&fake_);
    server_ = builder.BuildAndStart();
    ASSERT_NE(port, 0);
    address_ = "127.0.0.1:" + std::to_string(port);
  }
  void TearDown() override {
    if (worker_) worker_->RequestShutdown();
    if (thread_.joinable()) thread_.join();
    server_->Shutdown();
  }
  void Start(WorkerConfig config = {}, uint64_t runner_memory_bytes = 0) {
    config.worker_id = "test:cpu";
    config.poll_wait_ms = 50;
    config.report_retry_budget = milliseconds(10000);
    auto runner = std::make_unique<FakeRunner>();
    runner->memory_bytes = runner_memory_bytes;
    runner->suggested_batch = runner_batch_;
    runner->waits_until = waits_until_;
    runner_ = runner.get();
    auto channel = grpc::CreateChannel(address_, grpc::InsecureChannelCredentials());
    worker_ =
        std::make_unique<Worker>(config, v1::WorkerService::NewStub(channel), std::move(runner));
    thread_ = std::thread([this] { run_status_ = worker_->Run(); });
  }
  // Polls `done` (under the fake's mutex) every 10 ms for up to 10 s.
  bool WaitFor(const std::function<bool()>& done) {
    for (int i = 0; i < 1000; ++i) {
      {
        std::lock_guard<std::mutex> lock(fake_.mu);
        if (done()) return true;
      }
      std::this_thread::sleep_for(milliseconds(10));
    }
    return false;
  }
  void StopAndJoin() {
    worker_->RequestShutdown();
    thread_.join();
  }

  FakeCoordinator fake_;
  std::unique_ptr<grpc::Server> server_;
  std::string address_;
  FakeRunner* runner_ = nullptr;
  uint32_t runner_batch_ = 0;          // the fake runner's suggested batch (Capabilities.max_batch)
  std::function<bool()> waits_until_;  // the fake runner's waits_until
  std::unique_ptr<Worker> worker_;
  std::thread thread_;
  absl::Status run_status_;
};

TEST_F(WorkerTest, CompletionIsRetriedWithTheSameLeaseId) {
  // Two UNAVAILABLE answers, then OK: exactly 3 CompleteJob calls, all for lease L1, and the
  // result carries the runner's 5 steps.
  fake_.complete_unavailable = 2;
  fake_.AddBatch({"ok"});
  Start();
  ASSERT_TRUE(WaitFor([&] { return fake_.completed_steps.size() == 1; }));
  StopAndJoin();
  EXPECT_EQ(fake_.complete_calls, (std::vector<std::string>{"L1", "L1", "L1"}));
  EXPECT_EQ(fake_.completed_steps[0], 5u);
  EXPECT_TRUE(fake_.fails.empty());
  EXPECT_EQ(worker_->counters().completed.load(), 1u);
  // The run takes ~100 ms and the completion retries >= 200 ms at a 20 ms heartbeat period:
  // expect several heartbeats for L1 (>= 2 allows for a slow, shared machine), and the last
  // one reports the final progress fraction 1.
  EXPECT_GE(fake_.heartbeats["L1"], 2);
  EXPECT_DOUBLE_EQ(fake_.last_progress["L1"].fraction(), 1.0);
  EXPECT_TRUE(run_status_.ok()) << run_status_;
}

TEST_F(WorkerTest, DivergenceFailsTheJobForGoodAndTheWorkerLivesOn) {
  fake_.AddBatch({"diverge"});
  fake_.AddBatch({"ok"});
  Start();
  ASSERT_TRUE(WaitFor([&] { return fake_.completed_steps.size() == 1; }));
  StopAndJoin();
  ASSERT_EQ(fake_.fails.size(), 1u);
  EXPECT_EQ(fake_.fails[0].lease_id, "L1");
  EXPECT_FALSE(fake_.fails[0].retryable);
  EXPECT_NE(fake_.fails[0].error.find("diverged at step 3"), std::string::npos)
      << fake_.fails[0].error;
  EXPECT_EQ(fake_.complete_calls, (std::vector<std::string>{"L2"}));
}

TEST_F(WorkerTest, HeartbeatCancelStopsTheRunAndFailsItNonRetryable) {
  fake_.cancel.insert("L1");
  fake_.AddBatch({"long"});
  Start();
  ASSERT_TRUE(WaitFor([&] { return fake_.fails.size() == 1; }));  // long job would take 20 s
  StopAndJoin();
  EXPECT_EQ(fake_.fails[0].error, "cancelled by coordinator");
  EXPECT_FALSE(fake_.fails[0].retryable);
  EXPECT_TRUE(fake_.complete_calls.empty());
}

TEST_F(WorkerTest, LostLeaseIsAbandonedWithoutReport) {
  fake_.invalid.insert("L1");
  fake_.AddBatch({"long"});
  fake_.AddBatch({"ok"});
  Start();
  ASSERT_TRUE(WaitFor([&] { return fake_.completed_steps.size() == 1; }));
  StopAndJoin();
  EXPECT_EQ(worker_->counters().abandoned.load(), 1u);
  EXPECT_TRUE(fake_.fails.empty());  // nothing reported for L1
  EXPECT_EQ(fake_.complete_calls, (std::vector<std::string>{"L2"}));
}

TEST_F(WorkerTest, ShutdownHandsBackAJobThatOutlivesTheDrainPeriod) {
  WorkerConfig config;
  config.drain = milliseconds(100);
  fake_.AddBatch({"long"});
  Start(config);
  ASSERT_TRUE(WaitFor([&] { return runner_->started.load() == 1; }));
  const auto t0 = std::chrono::steady_clock::now();
  StopAndJoin();
  // Drain 100 ms + one 20 ms step: well under the job's 20 s; allow 5 s for a loaded machine.
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  ASSERT_EQ(fake_.fails.size(), 1u);
  EXPECT_EQ(fake_.fails[0].error, "worker shutting down");
  EXPECT_TRUE(fake_.fails[0].retryable);
  EXPECT_TRUE(run_status_.ok());
}

TEST_F(WorkerTest, ShutdownLetsAShortJobFinishWithinTheDrainPeriod) {
  WorkerConfig config;
  config.drain = milliseconds(10000);
  fake_.AddBatch({"ok", "ok"});  // one batch: both members run within the drain period
  fake_.AddBatch({"ok"});        // never acquired: no new jobs after the shutdown request
  Start(config);
  ASSERT_TRUE(WaitFor([&] { return runner_->started.load() == 1; }));
  StopAndJoin();
  EXPECT_EQ(fake_.completed_steps.size(), 2u);
  EXPECT_TRUE(fake_.fails.empty());
  EXPECT_EQ(runner_->BatchSizes(), std::vector<std::size_t>{2});
  // A clean exit says goodbye once, after the batch was finished.
  EXPECT_EQ(fake_.unregistered, std::vector<std::string>{"test:cpu"});
}

TEST_F(WorkerTest, ShutdownHandsBackEveryMemberStillRunningAfterTheDrainPeriod) {
  WorkerConfig config;
  config.drain = milliseconds(100);
  fake_.AddBatch({"long", "ok"});
  Start(config);
  ASSERT_TRUE(WaitFor([&] { return runner_->started.load() == 1; }));
  StopAndJoin();
  // Past the drain deadline every member's cancel is true: both handed back, retryable.
  ASSERT_EQ(fake_.fails.size(), 2u);
  for (const FailCall& f : fake_.fails) {
    EXPECT_EQ(f.error, "worker shutting down") << f.lease_id;
    EXPECT_TRUE(f.retryable) << f.lease_id;
  }
  EXPECT_TRUE(fake_.complete_calls.empty());
}

TEST_F(WorkerTest, AWorkerRefusedAtRegistrationDoesNotUnregister) {
  fake_.refuse_token = true;
  Start();
  thread_.join();
  EXPECT_TRUE(fake_.unregistered.empty());
}

TEST_F(WorkerTest, BatchIsOneRunnerCallAndEachLeaseIsReportedInOrder) {
  WorkerConfig config;
  config.max_batch = 3;
  fake_.AddBatch({"ok", "ok", "ok"});
  Start(config);
  ASSERT_TRUE(WaitFor([&] { return fake_.completed_steps.size() == 3; }));
  StopAndJoin();
  EXPECT_EQ(fake_.complete_calls, (std::vector<std::string>{"L1", "L2", "L3"}));
  EXPECT_EQ(fake_.max_batch_seen, 3u);  // advertised in the capabilities
  EXPECT_EQ(runner_->BatchSizes(), std::vector<std::size_t>{3});
  // The last member's lease was heartbeated while the batch ran (>= 300 ms at a 20 ms period).
  // (A member's lease is beaten only until it is reported: see
  // AMemberIsCompletedWhileTheRestOfItsBatchRuns.)
  EXPECT_GE(fake_.heartbeats["L3"], 1);
}

// A member is reported the moment it ends, success and failure alike: member 3 ("waits") runs
// until the coordinator has member 1's CompleteJob and member 2's FailJob, which the worker
// sends from its reporting thread while the runner thread is still inside member 3's run.
// Before early reporting it would wait its full 10 s and L1, L2 would be reported after it.
TEST_F(WorkerTest, AMemberIsCompletedWhileTheRestOfItsBatchRuns) {
  WorkerConfig config;
  config.max_batch = 3;
  fake_.AddBatch({"ok", "diverge", "waits"});
  waits_until_ = [this] {
    std::lock_guard<std::mutex> lock(fake_.mu);
    return !fake_.completed_steps.empty() && !fake_.fails.empty();
  };
  Start(config);
  ASSERT_TRUE(WaitFor([&] { return fake_.completed_steps.size() == 2; }));
  StopAndJoin();
  EXPECT_TRUE(runner_->waited.load());
  EXPECT_EQ(runner_->BatchSizes(), std::vector<std::size_t>{3});  // one batch of all three
  EXPECT_EQ(fake_.complete_calls, (std::vector<std::string>{"L1", "L3"}));
  ASSERT_EQ(fake_.fails.size(), 1u);
  EXPECT_EQ(fake_.fails[0].lease_id, "L2");
  EXPECT_FALSE(fake_.fails[0].retryable);  // a divergence
}

// Without --batch the worker takes the backend's suggestion (a GPU runner: its SM count), and
// never less than one job.
TEST_F(WorkerTest, WithoutABatchSizeTheRunnersSuggestionIsUsed) {
  runner_batch_ = 2;
  fake_.AddBatch({"ok", "ok"});
  Start();
  ASSERT_TRUE(WaitFor([&] { return fake_.completed_steps.size() == 2; }));
  StopAndJoin();
  EXPECT_EQ(fake_.max_batch_seen, 2u);
  EXPECT_EQ(runner_->BatchSizes(), std::vector<std::size_t>{2});
}

TEST_F(WorkerTest, ARunnerWithoutASuggestionGetsBatchesOfOne) {
  fake_.AddBatch({"ok"});
  Start();  // the fake suggests 0
  ASSERT_TRUE(WaitFor([&] { return fake_.completed_steps.size() == 1; }));
  StopAndJoin();
  EXPECT_EQ(fake_.max_batch_seen, 1u);
}

TEST_F(WorkerTest, ADivergingMemberFailsAloneAndTheOthersComplete) {
  WorkerConfig config;
  config.max_batch = 3;
  fake_.AddBatch({"ok", "diverge", "ok"});
  Start(config);
  ASSERT_TRUE(
      WaitFor([&] { return fake_.completed_steps.size() == 2 && fake_.fails.size() == 1; }));
  StopAndJoin();
  EXPECT_EQ(runner_->BatchSizes(), std::vector<std::size_t>{3});
  EXPECT_EQ(fake_.fails[0].lease_id, "L2");
  EXPECT_FALSE(fake_.fails[0].retryable);
  EXPECT_EQ(fake_.complete_calls, (std::vector<std::string>{"L1", "L3"}));
}

TEST_F(WorkerTest, CancelOfOneMemberStopsOnlyIt) {
  WorkerConfig config;
  config.max_batch = 2;
  fake_.cancel.insert("L1");
  fake_.AddBatch({"long", "ok"});
  Start(config);
  ASSERT_TRUE(
      WaitFor([&] { return fake_.fails.size() == 1 && fake_.completed_steps.size() == 1; }));
  StopAndJoin();
  EXPECT_EQ(fake_.fails[0].lease_id, "L1");
  EXPECT_EQ(fake_.fails[0].error, "cancelled by coordinator");
  EXPECT_FALSE(fake_.fails[0].retryable);
  EXPECT_EQ(fake_.complete_calls, (std::vector<std::string>{"L2"}));
}

// The batch's members share the worker's memory: a member that does not fit beside the ones
// before it is handed back (retryable) with the numbers; the others run. The worker process's
// own share (64 MiB of the estimate, limits.cc) counts once per batch, not once per member.
class BatchMemoryTest : public WorkerTest {
 protected:
  // Two leases "ok" whose specs hold 10,000 explicit particles: ~83.5 MiB estimated alone
  // (64 MiB process + 10,000 × 2,048 B), ~19.5 MiB more for a second member.
  void AddTwoLargeJobs() {
    std::vector<v1::Lease> batch;
    for (int k = 1; k <= 2; ++k) {
      v1::Lease lease;
      lease.set_job_id(absl::StrCat("J", k));
      lease.set_lease_id(absl::StrCat("L", k));
      lease.set_job_name("ok");
      lease.mutable_spec()->mutable_scenario()->set_name("ok");
      for (int p = 0; p < 10000; ++p) lease.mutable_spec()->mutable_scene()->add_particles();
      batch.push_back(lease);
    }
    std::lock_guard<std::mutex> lock(fake_.mu);
    fake_.batches.push_back(batch);
  }
};

TEST_F(BatchMemoryTest, AMemberThatDoesNotFitBesideTheBatchIsHandedBack) {
  WorkerConfig config;
  config.max_batch = 2;
  AddTwoLargeJobs();
  // 125 MiB: the budget (100 MiB) holds the first (83.5) but not the second beside it (103).
  Start(config, /*runner_memory_bytes=*/125 << 20);
  ASSERT_TRUE(
      WaitFor([&] { return fake_.fails.size() == 1 && fake_.completed_steps.size() == 1; }));
  StopAndJoin();
  EXPECT_EQ(runner_->BatchSizes(), std::vector<std::size_t>{1});
  EXPECT_EQ(fake_.complete_calls, (std::vector<std::string>{"L1"}));
  EXPECT_EQ(fake_.fails[0].lease_id, "L2");
  EXPECT_TRUE(fake_.fails[0].retryable);
  EXPECT_NE(fake_.fails[0].error.find("beside ~84 MiB of the batch's other jobs"),
            std::string::npos)
      << fake_.fails[0].error;
}

TEST_F(BatchMemoryTest, TheProcessShareCountsOncePerBatch) {
  WorkerConfig config;
  config.max_batch = 2;
  AddTwoLargeJobs();
  // 150 MiB: budget 120 MiB >= 83.5 + 19.5; counting 64 MiB per member (167 MiB) would not fit.
  Start(config, /*runner_memory_bytes=*/150 << 20);
  ASSERT_TRUE(WaitFor([&] { return fake_.completed_steps.size() == 2; }));
  StopAndJoin();
  EXPECT_EQ(runner_->BatchSizes(), std::vector<std::size_t>{2});
  EXPECT_TRUE(fake_.fails.empty());
}

TEST_F(WorkerTest, RegistersAgainAfterTheCoordinatorWasAway) {
  // Two failed polls -> two more registrations (1 initial + 2), then the job runs.
  fake_.acquire_unavailable = 2;
  fake_.AddBatch({"ok"});
  Start();
  ASSERT_TRUE(WaitFor([&] { return fake_.completed_steps.size() == 1; }));
  StopAndJoin();
  EXPECT_EQ(fake_.registrations, 3);
}

TEST_F(WorkerTest, RefusedTokenEndsRunWithThatStatus) {
  fake_.refuse_token = true;
  Start();
  thread_.join();
  EXPECT_EQ(run_status_.code(), absl::StatusCode::kUnauthenticated);
}

TEST_F(WorkerTest, RefusedRegistrationEndsRunInsteadOfRetryingForever) {
  fake_.refuse_id = true;
  Start();
  thread_.join();
  EXPECT_EQ(run_status_.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(fake_.registrations, 1);  // no retry loop
}

// Issue 7 item 1: a result over the coordinator's message limit is refused with
// RESOURCE_EXHAUSTED by gRPC itself. The worker must not retry it as transient (it did for
// 120 s, then the lease expired and the cause was lost): one CompleteJob, then FailJob
// non-retryable carrying the reason.
class SmallMessageWorkerTest : public WorkerTest {
 protected:
  void SetUp() override { StartServer(1 << 20); }  // 1 MiB; the "large" result is ~3 MB
};

TEST_F(SmallMessageWorkerTest, ResultOverTheMessageLimitFailsAtOnceWithTheReason) {
  fake_.AddBatch({"large"});
  fake_.AddBatch({"ok"});
  Start();
  ASSERT_TRUE(WaitFor([&] { return fake_.completed_steps.size() == 1; }));
  StopAndJoin();
  ASSERT_EQ(fake_.fails.size(), 1u);
  EXPECT_EQ(fake_.fails[0].lease_id, "L1");
  EXPECT_FALSE(fake_.fails[0].retryable);
  EXPECT_NE(fake_.fails[0].error.find("coordinator refused the result"), std::string::npos)
      << fake_.fails[0].error;
  // The refused upload never reached the handler (gRPC refused it); the next job went through.
  EXPECT_EQ(fake_.complete_calls, (std::vector<std::string>{"L2"}));
}

TEST_F(WorkerTest, ResourceExhaustedFromTheCoordinatorIsNotRetried) {
  fake_.complete_too_large = true;
  fake_.AddBatch({"ok"});
  Start();
  ASSERT_TRUE(WaitFor([&] { return fake_.fails.size() == 1; }));
  StopAndJoin();
  EXPECT_EQ(fake_.complete_calls.size(), 1u);  // no retry
  EXPECT_FALSE(fake_.fails[0].retryable);
  EXPECT_NE(fake_.fails[0].error.find("result over the limit"), std::string::npos);
}

TEST_F(WorkerTest, ResultLargerThanTheUploadLimitFailsWithoutUploading) {
  WorkerConfig config;
  config.max_upload_bytes = 1 << 20;
  fake_.AddBatch({"large"});
  Start(config);
  ASSERT_TRUE(WaitFor([&] { return fake_.fails.size() == 1; }));
  StopAndJoin();
  EXPECT_TRUE(fake_.complete_calls.empty());
  EXPECT_FALSE(fake_.fails[0].retryable);
  // The message gives the size and the state-sample count (20) of the refused result.
  EXPECT_NE(fake_.fails[0].error.find("more than the message limit 1048576 bytes (20 state"),
            std::string::npos)
      << fake_.fails[0].error;
}

// Item 5: a non-finite number fails the job naming the field; nothing is uploaded.
TEST_F(WorkerTest, NonFiniteResultFailsTheJobNamingTheField) {
  fake_.AddBatch({"infinite"});
  Start();
  ASSERT_TRUE(WaitFor([&] { return fake_.fails.size() == 1; }));
  StopAndJoin();
  EXPECT_TRUE(fake_.complete_calls.empty());
  EXPECT_FALSE(fake_.fails[0].retryable);
  EXPECT_NE(fake_.fails[0].error.find("result.curve[1].piston_force_n: not finite (inf)"),
            std::string::npos)
      << fake_.fails[0].error;
}

// Item 2: a job whose memory estimate exceeds the worker's memory is handed back with the
// numbers before the runner allocates anything.
TEST_F(WorkerTest, SpecNeedingMoreMemoryThanTheWorkerHasIsRefusedBeforeRunning) {
  fake_.AddBatch({"ok"});
  Start(WorkerConfig{}, /*runner_memory_bytes=*/1 << 20);  // 1 MiB < the 64 MiB base estimate
  ASSERT_TRUE(WaitFor([&] { return fake_.fails.size() == 1; }));
  StopAndJoin();
  EXPECT_EQ(runner_->started.load(), 0);
  EXPECT_TRUE(fake_.fails[0].retryable);  // a worker with more memory may take it
  EXPECT_NE(fake_.fails[0].error.find("this worker allows 1 MiB (80% of 1 MiB)"), std::string::npos)
      << fake_.fails[0].error;
}

// Item 2: no allocation failure can kill a worker (it died three times on one spec): a lone
// job fails for good with the reason, and the worker runs the next job.
TEST_F(WorkerTest, AllocationFailureFailsTheJobAndTheWorkerLivesOn) {
  fake_.AddBatch({"oom"});
  fake_.AddBatch({"ok"});
  Start();
  ASSERT_TRUE(WaitFor([&] { return fake_.fails.size() == 1 && fake_.complete_calls.size() == 1; }));
  StopAndJoin();
  EXPECT_EQ(fake_.fails[0].lease_id, "L1");
  EXPECT_FALSE(fake_.fails[0].retryable);  // the same spec would fail the same way
  EXPECT_NE(fake_.fails[0].error.find("worker out of memory"), std::string::npos)
      << fake_.fails[0].error;
  EXPECT_EQ(fake_.complete_calls[0], "L2");
}

// In a batch the allocation that failed cannot be laid at one member's door: every member is
// handed back (retryable; alone or in a smaller batch it may fit), and the worker lives on.
TEST_F(WorkerTest, AllocationFailureInABatchHandsBackEveryMember) {
  WorkerConfig config;
  config.max_batch = 2;
  fake_.AddBatch({"oom", "ok"});
  fake_.AddBatch({"ok"});
  Start(config);
  ASSERT_TRUE(WaitFor([&] { return fake_.fails.size() == 2 && fake_.complete_calls.size() == 1; }));
  StopAndJoin();
  for (const FailCall& f : fake_.fails) {
    EXPECT_TRUE(f.retryable) << f.lease_id;
    EXPECT_NE(f.error.find("worker out of memory"), std::string::npos) << f.error;
  }
  EXPECT_EQ(fake_.complete_calls[0], "L3");
}

// Item 2: a spec over a resource limit fails for good before the runner is called.
TEST_F(WorkerTest, SpecOverAResourceLimitFailsBeforeRunning) {
  v1::Lease lease;
  lease.set_job_id("J9");
  lease.set_lease_id("L9");
  lease.set_job_name("ok");
  lease.mutable_spec()->mutable_scenario()->set_name("ok");
  for (int m = 0; m < 300; ++m) lease.mutable_spec()->mutable_scene()->add_materials();
  {
    std::lock_guard<std::mutex> lock(fake_.mu);
    fake_.batches.push_back({lease});
  }
  Start();
  ASSERT_TRUE(WaitFor([&] { return fake_.fails.size() == 1; }));
  StopAndJoin();
  EXPECT_EQ(runner_->started.load(), 0);
  EXPECT_FALSE(fake_.fails[0].retryable);
  EXPECT_NE(fake_.fails[0].error.find("scene.materials: 300 materials, more than the limit 256"),
            std::string::npos)
      << fake_.fails[0].error;
}

}  // namespace
}  // namespace bpmcal::worker
