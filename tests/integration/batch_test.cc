// A batch worker (bpmcal-worker --batch K, CPU batch) against the real coordinator over
// loopback: the K jobs of one AcquireJob run as one batch, and each keeps what a lone job has:
// its own result (the same bits as on a --batch 1 worker), reported as soon as it ends while
// the others run on, its own failure, cancel, lease expiry after kill -9, and hand-back on
// SIGTERM.
#include <signal.h>

#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "tests/integration/fixture.h"
#include "tests/physics/physics_testing.h"

namespace bpmcal::itest {
namespace {

using std::chrono::seconds;

// The bonded pair of examples/bonded-pair (4,000 steps of 50 ns) with particle 1 pulled away at
// (k + 1) × 10 mm/s, so that the members of a batch differ; progress (and cancel polls) every
// 1,000 steps.
v1::SimulationSpec BondedPair(int k) {
  v1::SimulationSpec spec = ReadJson<v1::SimulationSpec>(std::string(BPMCAL_SOURCE_DIR) +
                                                         "/examples/bonded-pair/spec.json");
  spec.mutable_scene()->mutable_particles(1)->mutable_velocity_m_s()->set_x(0.01 * (k + 1));
  spec.mutable_scenario()->mutable_outputs()->set_progress_interval_steps(1000);
  return spec;
}

// The bonded pair at Δt = 10 µs, forced past its stability limit (~3 µs: bond stiffness
// E A / L ≈ 600 N/m on a 1.3e-9 kg particle, 2/ω ≈ 2.9 µs): it passes validation and blows up
// within its 1,000 steps (the explicit integrator's amplification per step is ~(ω Δt)² ≈ 50).
v1::SimulationSpec Diverging() {
  v1::SimulationSpec spec = BondedPair(0);
  v1::Scenario* sc = spec.mutable_scenario();
  sc->set_time_step_s(1e-5);
  sc->set_force_time_step(true);
  sc->mutable_dynamic()->set_end_time_s(1e-2);
  sc->mutable_dynamic()->clear_output_times_s();
  sc->mutable_dynamic()->add_output_times_s(1e-2);
  return spec;
}

// The result's deterministic bytes, without the facts that describe the machine
// (physics_testing.h: the same helper as the solver's bit-identity tests).
std::string ResultBytes(v1::CalibrationService::Stub& stub, const std::string& id) {
  v1::GetJobResultRequest req;
  req.set_id(id);
  v1::GetJobResultResponse resp;
  grpc::ClientContext ctx;
  Authorize(&ctx, "");
  const grpc::Status s = stub.GetJobResult(&ctx, req, &resp);
  EXPECT_TRUE(s.ok()) << id << ": " << s.error_message();
  v1::SimulationResult r = resp.result();
  physics_testing::ClearNondeterministicFacts(&r);
  return physics_testing::DeterministicBytes(r);
}

// Member 2 of the first test also asks for VTK snapshots every 50 µs (its own job files).
v1::SimulationSpec Member(int k) {
  v1::SimulationSpec spec = BondedPair(k);
  if (k == 2) spec.mutable_scenario()->mutable_outputs()->set_vtk_interval_s(5e-5);
  return spec;
}

// "name sha256" of each of a job's files, in the coordinator's order.
std::vector<std::string> Files(v1::CalibrationService::Stub& stub, const std::string& id) {
  v1::ListJobArtifactsRequest req;
  req.set_job_id(id);
  v1::ListJobArtifactsResponse resp;
  grpc::ClientContext ctx;
  Authorize(&ctx, "");
  const grpc::Status s = stub.ListJobArtifacts(&ctx, req, &resp);
  EXPECT_TRUE(s.ok()) << id << ": " << s.error_message();
  std::vector<std::string> out;
  for (const v1::JobArtifact& a : resp.artifacts()) out.push_back(a.name() + " " + a.sha256());
  return out;
}

// Occurrences of `needle` in `text`.
int Occurrences(const std::string& text, const std::string& needle) {
  int n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// The stall fault's name (worker.h, fault_stall_on_job_name): in a batch such a job holds the
// batch at its first progress report once no member without that name is running.
const char kStall[] = "long";

class BatchWorkerTest : public ServiceTest {
 protected:
  // The set-up of the stall tests: starts the coordinator, queues `jobs` (name, spec) in that
  // order and then starts worker `id` with --batch <jobs> and the stall on kStall, plus
  // `flags`; all are queued first, so its first acquire takes them as one batch. Returns the
  // ids, in the order of `jobs`.
  std::vector<std::string> StartStallBatch(
      const std::vector<std::pair<std::string, v1::SimulationSpec>>& jobs, const std::string& id,
      std::vector<std::string> flags = {}) {
    StartCoordinator();
    if (HasFatalFailure()) return {};
    std::vector<std::string> ids;
    for (const auto& [name, spec] : jobs) ids.push_back(Submit(*clients_->calibration, spec, name));
    flags.insert(flags.begin(),
                 {"--batch", std::to_string(jobs.size()), "--fault-stall-on-job-name", kStall});
    worker_ = StartWorker(coordinator_->address(), dir_.path(), id, flags);
    return ids;
  }
  // True once every job of `ended` has SUCCEEDED and `held` is LEASED to `worker` with progress
  // (with no other member running it is held at that report or the next).
  bool EndedAndHeld(const std::vector<std::string>& ended, const std::string& held,
                    const std::string& worker) {
    for (const std::string& id : ended) {
      if (GetJob(*clients_->calibration, id).state() != v1::JOB_STATE_SUCCEEDED) return false;
    }
    const v1::Job j = GetJob(*clients_->calibration, held);
    return j.state() == v1::JOB_STATE_LEASED && j.worker_id() == worker && j.progress().steps() > 0;
  }
  // True once every job is LEASED to `worker` and one has reported progress (all named kStall:
  // the first report holds the batch, every member mid-run).
  bool AllHeld(const std::vector<std::string>& ids, const std::string& worker) {
    bool progress = false;
    for (const std::string& id : ids) {
      const v1::Job j = GetJob(*clients_->calibration, id);
      if (j.state() != v1::JOB_STATE_LEASED || j.worker_id() != worker) return false;
      progress = progress || j.progress().steps() > 0;
    }
    return progress;
  }
  void Cancel(const std::string& id) { ASSERT_TRUE(CancelJob(*clients_->calibration, id).ok()); }

  std::unique_ptr<Process> worker_;  // the stall batch's worker
};

// Three bonded pairs (4,000 steps each) and the 20,000-step job named kStall, one batch.
std::vector<std::pair<std::string, v1::SimulationSpec>> ThreePairsAndLong() {
  std::vector<std::pair<std::string, v1::SimulationSpec>> jobs;
  for (int k = 0; k < 3; ++k) jobs.emplace_back(absl::StrCat("m", k), BondedPair(k));
  jobs.emplace_back(kStall, TinySpec(kStall, 20000));
  return jobs;
}

TEST_F(BatchWorkerTest, BatchOfFourIsOneAcquireWithTheBitsOfLoneRuns) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  // All four are queued before the worker exists, so one acquire can take them.
  std::vector<std::string> batched, alone;
  for (int k = 0; k < 4; ++k) {
    batched.push_back(Submit(*clients_->calibration, Member(k), absl::StrCat("b", k)));
  }
  auto w4 = StartWorker(coordinator_->address(), dir_.path(), "w4", {"--batch", "4"});
  for (const v1::Job& j : WaitTerminal(*clients_->calibration, batched, seconds(120))) {
    EXPECT_EQ(j.state(), v1::JOB_STATE_SUCCEEDED) << j.id() << " " << j.error();
    EXPECT_EQ(j.worker_id(), "w4");
  }
  w4->Signal(SIGTERM);
  ASSERT_EQ(w4->Wait(seconds(30)), 0);
  // One acquire: the store has the four leases granted at one instant, and the worker logged
  // one batch of four.
  EXPECT_EQ(Count("SELECT COUNT(*) FROM events WHERE kind = 'leased' AND worker_id = 'w4'"), 4);
  EXPECT_EQ(Count("SELECT COUNT(DISTINCT time_ms) FROM events WHERE kind = 'leased' AND "
                  "worker_id = 'w4'"),
            1);
  const std::string log4 = ReadFile(w4->log_path());
  EXPECT_EQ(Occurrences(log4, "event=batch_started worker=w4 members=4 leases=4"), 1) << log4;
  EXPECT_EQ(Occurrences(log4, "event=batch_started"), 1) << log4;

  // The same specs on a --batch 1 worker: one batch of one per job, the same bits.
  for (int k = 0; k < 4; ++k) {
    alone.push_back(Submit(*clients_->calibration, Member(k), absl::StrCat("a", k)));
  }
  auto w1 = StartWorker(coordinator_->address(), dir_.path(), "w1", {"--batch", "1"});
  for (const v1::Job& j : WaitTerminal(*clients_->calibration, alone, seconds(120))) {
    EXPECT_EQ(j.state(), v1::JOB_STATE_SUCCEEDED) << j.id() << " " << j.error();
  }
  EXPECT_EQ(Occurrences(ReadFile(w1->log_path()), "event=batch_started worker=w1 members=1"), 4);
  std::vector<std::string> bytes;
  for (int k = 0; k < 4; ++k) {
    bytes.push_back(ResultBytes(*clients_->calibration, batched[k]));
    EXPECT_FALSE(bytes.back().empty());
    EXPECT_EQ(bytes.back(), ResultBytes(*clients_->calibration, alone[k])) << "member " << k;
  }
  // The comparison is not vacuous: the members pull at different speeds, so differ.
  for (int k = 1; k < 4; ++k) EXPECT_NE(bytes[k], bytes[0]) << "member " << k;
  for (const std::string& id : batched) EXPECT_EQ(ResultRows(id), 1);
  // Job files: only member 2 asked for them; its series is the lone run's, file for file.
  const std::vector<std::string> files = Files(*clients_->calibration, batched[2]);
  EXPECT_GE(files.size(), 5u);  // >= 5 snapshots' files and the .pvd collections
  EXPECT_EQ(files, Files(*clients_->calibration, alone[2]));
  for (int k : {0, 1, 3}) EXPECT_TRUE(Files(*clients_->calibration, batched[k]).empty()) << k;
}

TEST_F(BatchWorkerTest, ADivergingMemberFailsAloneAndTheOthersComplete) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  std::vector<std::string> ids;
  for (int k = 0; k < 3; ++k) {
    ids.push_back(Submit(*clients_->calibration, BondedPair(k), absl::StrCat("ok", k)));
  }
  const std::string bad = Submit(*clients_->calibration, Diverging(), "diverging");
  ids.insert(ids.begin() + 1, bad);  // in the middle of the batch
  auto w = StartWorker(coordinator_->address(), dir_.path(), "w4", {"--batch", "4"});
  const std::vector<v1::Job> jobs = WaitTerminal(*clients_->calibration, ids, seconds(120));
  for (const v1::Job& j : jobs) {
    if (j.id() == bad) {
      EXPECT_EQ(j.state(), v1::JOB_STATE_FAILED);
      EXPECT_NE(j.error().find("diverged"), std::string::npos) << j.error();
      EXPECT_EQ(j.attempts(), 1u);  // a divergence is not retried: the same bits again
      EXPECT_EQ(ResultRows(j.id()), 0);
    } else {
      EXPECT_EQ(j.state(), v1::JOB_STATE_SUCCEEDED) << j.id() << " " << j.error();
      EXPECT_EQ(ResultRows(j.id()), 1);
    }
  }
  EXPECT_EQ(Occurrences(ReadFile(w->log_path()), "event=batch_started worker=w4 members=4"), 1);
  EXPECT_TRUE(w->Running());
}

// Two jobs of one batch, their stop times 10x apart (2,000 and 20,000 steps of 1 us): the
// short one is completed while the long one still runs (held there by the stall, so "still
// running" does not depend on speed), with the bits of a --batch 1 run of its spec.
TEST_F(BatchWorkerTest, TheShortMemberSucceedsWhileTheLongOneStillRuns) {
  const v1::SimulationSpec short_spec = TinySpec("short", 2000);
  const std::vector<std::string> ids =
      StartStallBatch({{"short", short_spec}, {kStall, TinySpec(kStall, 20000)}}, "wa");
  ASSERT_EQ(ids.size(), 2u);
  const std::string& short_id = ids[0];
  const std::string& long_id = ids[1];
  ASSERT_TRUE(Eventually([&] { return EndedAndHeld({short_id}, long_id, "wa"); }, seconds(60)));
  // The store: the short job's result and its one 'succeeded' event are in, and the long job
  // has no terminal event yet; its lease is still wa's (heartbeated, not expired).
  EXPECT_EQ(ResultRows(short_id), 1);
  EXPECT_EQ(
      Count("SELECT COUNT(*) FROM events WHERE kind = 'succeeded' AND job_id = '" + short_id + "'"),
      1);
  EXPECT_EQ(
      Count("SELECT COUNT(*) FROM events WHERE job_id = '" + long_id +
            "' AND kind IN ('succeeded', 'failed', 'cancelled', 'lease-expired', 'requeued')"),
      0);
  const v1::Job held = GetJob(*clients_->calibration, long_id);
  EXPECT_EQ(held.state(), v1::JOB_STATE_LEASED);
  EXPECT_EQ(held.attempts(), 1u);
  // The same spec on a --batch 1 worker (wa is busy with its batch): the same bits.
  const std::string again = Submit(*clients_->calibration, short_spec, "short again");
  auto w1 = StartWorker(coordinator_->address(), dir_.path(), "w1", {"--batch", "1"});
  const std::vector<v1::Job> done = WaitTerminal(*clients_->calibration, {again}, seconds(60));
  ASSERT_EQ(done[0].state(), v1::JOB_STATE_SUCCEEDED) << done[0].error();
  EXPECT_EQ(done[0].worker_id(), "w1");
  const std::string bytes = ResultBytes(*clients_->calibration, short_id);
  EXPECT_FALSE(bytes.empty());
  EXPECT_EQ(bytes, ResultBytes(*clients_->calibration, again));
  // The long one ends (cancelled) after the short one's success, in the same single batch.
  ASSERT_NO_FATAL_FAILURE(Cancel(long_id));
  EXPECT_EQ(WaitTerminal(*clients_->calibration, {long_id}, seconds(60))[0].state(),
            v1::JOB_STATE_CANCELLED);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM events s JOIN events c ON s.kind = 'succeeded' AND "
                  "s.job_id = '" +
                  short_id + "' AND c.kind = 'cancelled' AND c.job_id = '" + long_id +
                  "' AND s.id < c.id"),
            1);
  EXPECT_EQ(Occurrences(ReadFile(worker_->log_path()), "event=batch_started worker=wa members=2"),
            1);
}

TEST_F(BatchWorkerTest, CancelOfOneMemberEndsOnlyItCancelled) {
  const std::vector<std::string> ids = StartStallBatch(ThreePairsAndLong(), "w4");
  const std::vector<std::string> pairs(ids.begin(), ids.begin() + 3);
  const std::string stalled = ids.back();
  ASSERT_TRUE(Eventually([&] { return EndedAndHeld(pairs, stalled, "w4"); }, seconds(60)));
  ASSERT_NO_FATAL_FAILURE(Cancel(stalled));
  for (const v1::Job& j : WaitTerminal(*clients_->calibration, ids, seconds(120))) {
    if (j.id() == stalled) {
      EXPECT_EQ(j.state(), v1::JOB_STATE_CANCELLED);
      EXPECT_EQ(ResultRows(j.id()), 0);
    } else {
      EXPECT_EQ(j.state(), v1::JOB_STATE_SUCCEEDED) << j.id() << " " << j.error();
      EXPECT_EQ(j.attempts(), 1u);  // the others ran on, in the same batch
      EXPECT_EQ(ResultRows(j.id()), 1);
    }
  }
  EXPECT_EQ(Occurrences(ReadFile(worker_->log_path()), "event=batch_started worker=w4 members=4"),
            1);
}

// kill -9 of a batch worker after its short members were completed: only the long one's lease
// expires, and only it runs again (on wb); one result per job.
TEST_F(BatchWorkerTest, KillNineAfterTheShortMembersCompletedReRunsOnlyTheLongOne) {
  const std::vector<std::string> ids = StartStallBatch(ThreePairsAndLong(), "wa");
  const std::vector<std::string> pairs(ids.begin(), ids.begin() + 3);
  const std::string stalled = ids.back();
  ASSERT_TRUE(Eventually([&] { return EndedAndHeld(pairs, stalled, "wa"); }, seconds(60)));
  worker_->Signal(SIGKILL);
  ASSERT_EQ(worker_->Wait(seconds(5)), 128 + SIGKILL);
  auto b = StartWorker(coordinator_->address(), dir_.path(), "wb", {"--batch", "4"});
  for (const v1::Job& j : WaitTerminal(*clients_->calibration, ids, seconds(120))) {
    EXPECT_EQ(j.state(), v1::JOB_STATE_SUCCEEDED) << j.id() << " " << j.error();
    EXPECT_EQ(ResultRows(j.id()), 1) << j.id();
    EXPECT_EQ(
        Count("SELECT COUNT(*) FROM events WHERE kind = 'leased' AND job_id = '" + j.id() + "'"),
        j.id() == stalled ? 2 : 1)
        << j.id();
    if (j.id() == stalled) {
      EXPECT_EQ(j.worker_id(), "wb");
      EXPECT_EQ(j.attempts(), 2u);  // wa's lease expired; wb's is the second
    } else {
      EXPECT_EQ(j.worker_id(), "wa");
      EXPECT_EQ(j.attempts(), 1u);  // completed before the kill: not run again
    }
  }
}

TEST_F(BatchWorkerTest, SigtermHandsBackEveryMemberOfTheRunningBatch) {
  // All four the same kind and length and all named kStall: the first progress report (step
  // 1,000 of 20,000) holds the batch with every member mid-run.
  std::vector<std::pair<std::string, v1::SimulationSpec>> jobs(4,
                                                               {kStall, TinySpec(kStall, 20000)});
  const std::vector<std::string> ids = StartStallBatch(jobs, "wa", {"--drain-seconds", "0.3"});
  ASSERT_TRUE(Eventually([&] { return AllHeld(ids, "wa"); }, seconds(60)));
  worker_->Signal(SIGTERM);
  EXPECT_EQ(worker_->Wait(seconds(30)), 0);
  for (const std::string& id : ids) {
    const v1::Job j = GetJob(*clients_->calibration, id);
    EXPECT_EQ(j.state(), v1::JOB_STATE_QUEUED) << id;  // handed back, waiting for a worker
    EXPECT_NE(j.error().find("worker shutting down"), std::string::npos) << j.error();
    EXPECT_EQ(ResultRows(id), 0);
  }
}

}  // namespace
}  // namespace bpmcal::itest
