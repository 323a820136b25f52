// A batch worker (bpmcal-worker --batch K, CPU batch) against the real coordinator over
// loopback: the K jobs of one AcquireJob run as one batch, and each keeps what a lone job has:
// its own result (the same bits as on a --batch 1 worker), its own failure, cancel, lease
// expiry after kill -9, and hand-back on SIGTERM.
#include <signal.h>

#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "google/protobuf/util/json_util.h"
#include "tests/integration/fixture.h"

namespace bpmcal::itest {
namespace {

using std::chrono::seconds;

// The bonded pair of examples/bonded-pair (4,000 steps of 50 ns) with particle 1 pulled away at
// (k + 1) × 10 mm/s, so that the members of a batch differ; progress (and cancel polls) every
// 1,000 steps.
v1::SimulationSpec BondedPair(int k) {
  v1::SimulationSpec spec;
  const std::string json =
      ReadFile(std::string(BPMCAL_SOURCE_DIR) + "/examples/bonded-pair/spec.json");
  const auto status = google::protobuf::util::JsonStringToMessage(json, &spec);
  EXPECT_TRUE(status.ok()) << status.ToString();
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

// The result's deterministic bytes, without the facts that describe the machine.
std::string ResultBytes(v1::CalibrationService::Stub& stub, const std::string& id) {
  v1::GetJobResultRequest req;
  req.set_id(id);
  v1::GetJobResultResponse resp;
  grpc::ClientContext ctx;
  Authorize(&ctx, "");
  const grpc::Status s = stub.GetJobResult(&ctx, req, &resp);
  EXPECT_TRUE(s.ok()) << id << ": " << s.error_message();
  v1::SimulationResult r = resp.result();
  v1::RunFacts* f = r.mutable_facts();
  f->clear_wall_time_s();
  f->clear_steps_per_s();
  f->clear_device();
  f->clear_threads();
  std::string bytes;
  {
    google::protobuf::io::StringOutputStream out(&bytes);
    google::protobuf::io::CodedOutputStream coded(&out);
    coded.SetSerializationDeterministic(true);
    r.SerializeToCodedStream(&coded);
  }
  return bytes;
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

// True once every job is LEASED to `worker` and `stalled` has reported progress (it is held
// at its first progress report, and with it the whole batch).
bool BatchHeld(v1::CalibrationService::Stub& stub, const std::vector<std::string>& ids,
               const std::string& stalled, const std::string& worker) {
  for (const std::string& id : ids) {
    const v1::Job j = GetJob(stub, id);
    if (j.state() != v1::JOB_STATE_LEASED || j.worker_id() != worker) return false;
    if (id == stalled && j.progress().steps() == 0) return false;
  }
  return true;
}

TEST_F(ServiceTest, BatchOfFourIsOneAcquireWithTheBitsOfLoneRuns) {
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

TEST_F(ServiceTest, ADivergingMemberFailsAloneAndTheOthersComplete) {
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

TEST_F(ServiceTest, CancelOfOneMemberEndsOnlyItCancelled) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  std::vector<std::string> ids;
  for (int k = 0; k < 3; ++k) {
    ids.push_back(Submit(*clients_->calibration, BondedPair(k), absl::StrCat("m", k)));
  }
  const std::string stalled = Submit(*clients_->calibration, TinySpec("long", 20000), "long");
  ids.push_back(stalled);
  auto w = StartWorker(coordinator_->address(), dir_.path(), "w4",
                       {"--batch", "4", "--fault-stall-on-job-name", "long"});
  ASSERT_TRUE(Eventually([&] { return BatchHeld(*clients_->calibration, ids, stalled, "w4"); },
                         seconds(60)));
  v1::CancelJobRequest req;
  req.set_id(stalled);
  v1::CancelJobResponse resp;
  grpc::ClientContext ctx;
  Authorize(&ctx, "");
  ASSERT_TRUE(clients_->calibration->CancelJob(&ctx, req, &resp).ok());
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
  EXPECT_EQ(Occurrences(ReadFile(w->log_path()), "event=batch_started worker=w4 members=4"), 1);
}

TEST_F(ServiceTest, KilledBatchWorkersJobsAllCompleteOnASecondWorker) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  std::vector<std::string> ids;
  for (int k = 0; k < 3; ++k) {
    ids.push_back(Submit(*clients_->calibration, BondedPair(k), absl::StrCat("m", k)));
  }
  const std::string stalled = Submit(*clients_->calibration, TinySpec("long", 20000), "long");
  ids.push_back(stalled);
  auto a = StartWorker(coordinator_->address(), dir_.path(), "wa",
                       {"--batch", "4", "--fault-stall-on-job-name", "long"});
  // The batch is held at the stalled member's first progress report: no member is reported.
  ASSERT_TRUE(Eventually([&] { return BatchHeld(*clients_->calibration, ids, stalled, "wa"); },
                         seconds(60)));
  a->Signal(SIGKILL);
  ASSERT_EQ(a->Wait(seconds(5)), 128 + SIGKILL);
  auto b = StartWorker(coordinator_->address(), dir_.path(), "wb", {"--batch", "4"});
  for (const v1::Job& j : WaitTerminal(*clients_->calibration, ids, seconds(120))) {
    EXPECT_EQ(j.state(), v1::JOB_STATE_SUCCEEDED) << j.id() << " " << j.error();
    EXPECT_EQ(j.worker_id(), "wb");
    EXPECT_EQ(j.attempts(), 2u);  // every lease of wa's batch expired; wb's is the second
    EXPECT_EQ(ResultRows(j.id()), 1);
  }
}

TEST_F(ServiceTest, SigtermHandsBackEveryMemberOfTheRunningBatch) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  std::vector<std::string> ids;
  // All four the same kind and length: on the same block schedule, every member is at its
  // first progress report (step 1,000 of 20,000) when the stalled one holds the batch there.
  for (int k = 0; k < 3; ++k) {
    const std::string name = absl::StrCat("m", k);
    ids.push_back(Submit(*clients_->calibration, TinySpec(name, 20000), name));
  }
  const std::string stalled = Submit(*clients_->calibration, TinySpec("long", 20000), "long");
  ids.push_back(stalled);
  auto a =
      StartWorker(coordinator_->address(), dir_.path(), "wa",
                  {"--batch", "4", "--fault-stall-on-job-name", "long", "--drain-seconds", "0.3"});
  ASSERT_TRUE(Eventually([&] { return BatchHeld(*clients_->calibration, ids, stalled, "wa"); },
                         seconds(60)));
  a->Signal(SIGTERM);
  EXPECT_EQ(a->Wait(seconds(30)), 0);
  for (const std::string& id : ids) {
    const v1::Job j = GetJob(*clients_->calibration, id);
    EXPECT_EQ(j.state(), v1::JOB_STATE_QUEUED) << id;  // handed back, waiting for a worker
    EXPECT_NE(j.error().find("worker shutting down"), std::string::npos) << j.error();
    EXPECT_EQ(ResultRows(id), 0);
  }
}

}  // namespace
}  // namespace bpmcal::itest
