// Real coordinator + real workers over loopback: throughput, crashes, restarts, poison jobs,
// duplicates, drain, cancel. Exactly-once recording is checked by counting rows in the
// results table with a read-only SQLite connection.
#include <signal.h>

#include <cmath>
#include <thread>

#include "absl/strings/str_cat.h"

#include "tests/integration/fixture.h"

namespace bpmcal::itest {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

// A short job: 2000 steps of 1 us (the collision of TinySpec is over after ~0.7 ms).
constexpr int kShortSteps = 2000;
// A long job: several seconds on one loaded core, a fraction of a second on a fast one. Tests
// that must act while a job runs do not rely on its length: the worker that should be "mid-job"
// runs with --fault-stall-on-job-name, which holds the job at its first progress report until
// it is cancelled, drained or its lease is lost.
constexpr int kLongSteps = BPMCAL_ITEST_LONG_STEPS;
const std::vector<std::string> kStallLong = {"--fault-stall-on-job-name", "long"};

TEST_F(ServiceTest, TwoWorkersRunTwentyJobsExactlyOnce) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  auto a = StartWorker(coordinator_->address(), dir_.path(), "wa");
  auto b = StartWorker(coordinator_->address(), dir_.path(), "wb");
  std::vector<std::string> ids;
  for (int i = 0; i < 20; ++i) {
    const std::string name = absl::StrCat("j", i);
    ids.push_back(Submit(*clients_->calibration, TinySpec(name, kShortSteps), name));
  }
  auto jobs = WaitTerminal(*clients_->calibration, ids, seconds(90));
  for (const v1::Job& j : jobs) {
    EXPECT_EQ(j.state(), v1::JOB_STATE_SUCCEEDED) << j.id() << " " << j.error();
  }
  // Exactly one result row per job, 20 in all.
  EXPECT_EQ(Count("SELECT COUNT(*) FROM results"), 20);
  EXPECT_EQ(Count("SELECT COUNT(DISTINCT job_id) FROM results"), 20);

  // The result travelled intact: two equal spheres approaching at 0.1 m/s each collide
  // (Hertz contact time ~0.2 ms, over by t ~0.7 ms < 2 ms) and separate at C_r * 0.1 m/s =
  // 0.05 m/s each (Tsuji damping is calibrated to give restitution C_r = 0.5; 10 % tolerance
  // for the Hertz-Tsuji approximation). Momentum is conserved: v0 + v1 = 0 (equal masses)
  // to rounding.
  v1::GetJobResultRequest req;
  req.set_id(ids[0]);
  v1::GetJobResultResponse resp;
  grpc::ClientContext ctx;
  Authorize(&ctx, "");
  ASSERT_TRUE(clients_->calibration->GetJobResult(&ctx, req, &resp).ok());
  ASSERT_GE(resp.result().states_size(), 1);
  const auto& last = resp.result().states(resp.result().states_size() - 1);
  ASSERT_EQ(last.particles_size(), 2);
  const double v0 = last.particles(0).velocity_m_s().x();
  const double v1x = last.particles(1).velocity_m_s().x();
  EXPECT_NEAR(v0, -0.05, 0.005);
  EXPECT_NEAR(v1x, 0.05, 0.005);
  EXPECT_NEAR(v0 + v1x, 0.0, 1e-12);
  EXPECT_NEAR(static_cast<double>(resp.result().facts().steps()), kShortSteps, 1.0);

  // Both workers are registered and alive.
  v1::ListWorkersResponse workers;
  grpc::ClientContext wctx;
  Authorize(&wctx, "");
  ASSERT_TRUE(clients_->calibration->ListWorkers(&wctx, v1::ListWorkersRequest(), &workers).ok());
  int alive = 0;
  for (const auto& w : workers.workers()) alive += w.alive() ? 1 : 0;
  EXPECT_EQ(alive, 2);
}

TEST_F(ServiceTest, KilledWorkersJobIsRerunElsewhereAndRecordedOnce) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  auto a = StartWorker(coordinator_->address(), dir_.path(), "wa", kStallLong);
  const std::string id = Submit(*clients_->calibration, TinySpec("long", kLongSteps), "long");
  // Wait until worker A runs it and has reported progress (so it is really mid-job).
  ASSERT_TRUE(Eventually(
      [&] {
        v1::Job j = GetJob(*clients_->calibration, id);
        return j.state() == v1::JOB_STATE_LEASED && j.worker_id() == "wa" &&
               j.progress().steps() > 0;
      },
      seconds(60)));
  a->Signal(SIGKILL);
  ASSERT_EQ(a->Wait(seconds(5)), 128 + SIGKILL);
  auto b = StartWorker(coordinator_->address(), dir_.path(), "wb");
  auto jobs = WaitTerminal(*clients_->calibration, {id}, seconds(120));
  EXPECT_EQ(jobs[0].state(), v1::JOB_STATE_SUCCEEDED) << jobs[0].error();
  EXPECT_EQ(jobs[0].worker_id(), "wb");
  EXPECT_EQ(jobs[0].attempts(), 2u);  // A's lease expired, B's lease is the second
  EXPECT_EQ(ResultRows(id), 1);
}

TEST_F(ServiceTest, KilledCoordinatorRestartsAndEveryJobCompletesOnce) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  const int port = coordinator_->port();
  // wa holds m0 mid-run (stalled at its first progress report), so at least one lease is live
  // when the coordinator dies, whatever the machine's speed; wb runs the others meanwhile.
  // wb starts only once wa holds m0: started together, whichever registers first takes m0
  // (process start order decides nothing on a loaded machine).
  auto a =
      StartWorker(coordinator_->address(), dir_.path(), "wa", {"--fault-stall-on-job-name", "m0"});
  std::vector<std::string> ids;
  for (int i = 0; i < 8; ++i) {
    const std::string name = absl::StrCat("m", i);
    ids.push_back(Submit(*clients_->calibration, TinySpec(name, kLongSteps / 8), name));
  }
  ASSERT_TRUE(Eventually(
      [&] {
        const v1::Job j = GetJob(*clients_->calibration, ids[0]);
        return j.state() == v1::JOB_STATE_LEASED && j.worker_id() == "wa" &&
               j.progress().steps() > 0;
      },
      seconds(60)));
  auto b = StartWorker(coordinator_->address(), dir_.path(), "wb");
  coordinator_->process().Signal(SIGKILL);
  ASSERT_EQ(coordinator_->process().Wait(seconds(5)), 128 + SIGKILL);
  std::this_thread::sleep_for(milliseconds(500));
  ASSERT_NO_FATAL_FAILURE(StartCoordinator(kFastLeases, port));
  // The restarted coordinator knows wa's lease on m0. wa never finishes it (stalled), so replace
  // it as a supervisor replaces a hung worker: its lease expires and wc runs m0.
  a->Signal(SIGKILL);
  ASSERT_EQ(a->Wait(seconds(5)), 128 + SIGKILL);
  auto c = StartWorker(coordinator_->address(), dir_.path(), "wc");
  auto jobs = WaitTerminal(*clients_->calibration, ids, seconds(240));
  for (const v1::Job& j : jobs) {
    EXPECT_EQ(j.state(), v1::JOB_STATE_SUCCEEDED) << j.id() << " " << j.error();
  }
  EXPECT_GE(jobs[0].attempts(), 2u);  // wa's lease on m0 survived the restart, then expired
  EXPECT_EQ(Count("SELECT COUNT(*) FROM results"), 8);
  EXPECT_EQ(Count("SELECT COUNT(DISTINCT job_id) FROM results"), 8);
  auto integrity = QueryText(db(), "PRAGMA integrity_check");
  ASSERT_TRUE(integrity.ok()) << integrity.status();
  EXPECT_EQ(*integrity, "ok");
}

TEST_F(ServiceTest, DuplicateCompleteJobIsRecordedOnce) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  const std::string id = Submit(*clients_->calibration, TinySpec("dup", kShortSteps), "dup");
  {
    v1::RegisterWorkerRequest req;
    req.set_worker_id("manual");
    req.mutable_capabilities()->set_backend(v1::BACKEND_CPU);
    req.mutable_capabilities()->set_max_batch(1);
    v1::RegisterWorkerResponse resp;
    grpc::ClientContext ctx;
    Authorize(&ctx, "");
    ASSERT_TRUE(clients_->worker->RegisterWorker(&ctx, req, &resp).ok());
  }
  v1::AcquireJobRequest areq;
  areq.set_worker_id("manual");
  areq.set_max_jobs(1);
  areq.set_wait_ms(1000);
  v1::AcquireJobResponse aresp;
  grpc::ClientContext actx;
  Authorize(&actx, "");
  ASSERT_TRUE(clients_->worker->AcquireJob(&actx, areq, &aresp).ok());
  ASSERT_EQ(aresp.leases_size(), 1);
  EXPECT_EQ(aresp.leases(0).job_id(), id);
  v1::CompleteJobRequest creq;
  creq.set_worker_id("manual");
  creq.set_lease_id(aresp.leases(0).lease_id());
  creq.mutable_result()->mutable_facts()->set_steps(7);
  bool recorded[2] = {false, false};
  for (int i = 0; i < 2; ++i) {
    v1::CompleteJobResponse cresp;
    grpc::ClientContext ctx;
    Authorize(&ctx, "");
    const grpc::Status s = clients_->worker->CompleteJob(&ctx, creq, &cresp);
    ASSERT_TRUE(s.ok()) << "call " << i << ": " << s.error_message();  // a duplicate is OK too
    recorded[i] = cresp.recorded();
  }
  EXPECT_TRUE(recorded[0]);
  EXPECT_FALSE(recorded[1]);
  EXPECT_EQ(ResultRows(id), 1);
  EXPECT_EQ(GetJob(*clients_->calibration, id).state(), v1::JOB_STATE_SUCCEEDED);
}

TEST_F(ServiceTest, PoisonJobEndsFailedAfterMaxAttemptsAndOthersStillRun) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator({"--lease-seconds", "1", "--heartbeat-ms", "200",
                                            "--max-wait-ms", "1000", "--max-attempts", "3"}));
  const std::string poison =
      Submit(*clients_->calibration, TinySpec("poison", kShortSteps), "poison");
  const std::string fine = Submit(*clients_->calibration, TinySpec("fine", kShortSteps), "fine");
  // Supervisor: restart the worker whenever it dies (as systemd/Slurm would).
  std::unique_ptr<Process> w;
  int starts = 0;
  std::vector<v1::Job> jobs;
  ASSERT_TRUE(Eventually(
      [&] {
        if (!w || !w->Running()) {
          w = StartWorker(coordinator_->address(), dir_.path(), "wp",
                          {"--fault-crash-on-job-name", "poison"});
          ++starts;
        }
        jobs = {GetJob(*clients_->calibration, poison), GetJob(*clients_->calibration, fine)};
        return jobs[0].state() == v1::JOB_STATE_FAILED &&
               jobs[1].state() == v1::JOB_STATE_SUCCEEDED;
      },
      seconds(60)));
  EXPECT_EQ(jobs[0].attempts(), 3u);
  EXPECT_FALSE(jobs[0].error().empty());
  EXPECT_GE(starts, 3);  // one crash per attempt
  EXPECT_EQ(ResultRows(poison), 0);
  EXPECT_EQ(ResultRows(fine), 1);
}

TEST_F(ServiceTest, SigtermHandsBackTheRunningJobAndExitsZero) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  std::vector<std::string> flags = kStallLong;
  flags.insert(flags.end(), {"--drain-seconds", "0.3"});
  auto a = StartWorker(coordinator_->address(), dir_.path(), "wa", flags);
  const std::string id = Submit(*clients_->calibration, TinySpec("long", kLongSteps), "long");
  ASSERT_TRUE(Eventually([&] { return GetJob(*clients_->calibration, id).progress().steps() > 0; },
                         seconds(60)));
  a->Signal(SIGTERM);
  EXPECT_EQ(a->Wait(seconds(30)), 0);
  const v1::Job j = GetJob(*clients_->calibration, id);
  EXPECT_EQ(j.state(), v1::JOB_STATE_QUEUED);  // handed back, waiting for another worker
  EXPECT_NE(j.error().find("worker shutting down"), std::string::npos) << j.error();
  EXPECT_EQ(ResultRows(id), 0);
}

TEST_F(ServiceTest, CancelReachesTheWorkerThroughItsHeartbeat) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  auto a = StartWorker(coordinator_->address(), dir_.path(), "wa", kStallLong);
  const std::string id = Submit(*clients_->calibration, TinySpec("long", kLongSteps), "long");
  ASSERT_TRUE(Eventually([&] { return GetJob(*clients_->calibration, id).progress().steps() > 0; },
                         seconds(60)));
  ASSERT_TRUE(CancelJob(*clients_->calibration, id).ok());
  auto jobs = WaitTerminal(*clients_->calibration, {id}, seconds(60));
  EXPECT_EQ(jobs[0].state(), v1::JOB_STATE_CANCELLED);
  EXPECT_TRUE(a->Running());  // the worker lives on
  EXPECT_EQ(ResultRows(id), 0);
}

}  // namespace
}  // namespace bpmcal::itest
