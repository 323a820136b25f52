// The coordinator's edge: validation (INVALID_ARGUMENT naming the field, oversized messages),
// tokens by role, and the bpmcal CLI end to end with its exit codes.
#include <filesystem>
#include <fstream>

#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "tests/integration/fixture.h"

namespace bpmcal::itest {
namespace {

using std::chrono::seconds;

// Expects `s` to be INVALID_ARGUMENT with `field` in the message.
void ExpectInvalid(const grpc::Status& s, const std::string& field) {
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
      << field << ": " << s.error_message();
  EXPECT_NE(s.error_message().find(field), std::string::npos) << s.error_message();
}

TEST_F(ServiceTest, BadRequestsAreRefusedNamingTheField) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  auto& cal = *clients_->calibration;
  {
    v1::SubmitSimulationRequest req;
    *req.mutable_spec() = TinySpec("bad", 100);
    req.mutable_spec()->mutable_scenario()->set_time_step_s(0);
    v1::SubmitSimulationResponse resp;
    grpc::ClientContext ctx;
    Authorize(&ctx, "");
    ExpectInvalid(cal.SubmitSimulation(&ctx, req, &resp), "time_step_s");
  }
  {
    v1::SubmitSimulationRequest req;
    *req.mutable_spec() = TinySpec("bad", 100);
    req.mutable_spec()->mutable_scene()->mutable_particles(1)->set_radius_m(-1);
    v1::SubmitSimulationResponse resp;
    grpc::ClientContext ctx;
    Authorize(&ctx, "");
    ExpectInvalid(cal.SubmitSimulation(&ctx, req, &resp), "radius_m");
  }
  {
    v1::ListJobsRequest req;
    req.set_state(static_cast<v1::JobState>(42));  // unknown enum value
    v1::ListJobsResponse resp;
    grpc::ClientContext ctx;
    Authorize(&ctx, "");
    ExpectInvalid(cal.ListJobs(&ctx, req, &resp), "state");
  }
  {
    v1::GetJobRequest req;  // empty id
    v1::GetJobResponse resp;
    grpc::ClientContext ctx;
    Authorize(&ctx, "");
    ExpectInvalid(cal.GetJob(&ctx, req, &resp), "id");
  }
  {
    v1::HeartbeatRequest req;  // no lease id
    req.set_worker_id("w");
    v1::HeartbeatResponse resp;
    grpc::ClientContext ctx;
    Authorize(&ctx, "");
    ExpectInvalid(clients_->worker->Heartbeat(&ctx, req, &resp), "lease_id");
  }
  {
    // 70 MiB name: above the coordinator's 64 MiB receive cap -> refused, not a crash.
    v1::SubmitSimulationRequest req;
    *req.mutable_spec() = TinySpec("big", 100);
    req.set_name(std::string(70 << 20, 'x'));
    v1::SubmitSimulationResponse resp;
    grpc::ClientContext ctx;
    Authorize(&ctx, "", std::chrono::milliseconds(30000));
    EXPECT_EQ(cal.SubmitSimulation(&ctx, req, &resp).error_code(),
              grpc::StatusCode::RESOURCE_EXHAUSTED);
  }
  // A worker whose --id the coordinator refuses exits 2 (configuration error) instead of
  // retrying forever.
  auto w = StartWorker(coordinator_->address(), dir_.path(), "bad/id");
  EXPECT_EQ(w->Wait(seconds(15)), 2) << ReadFile(w->log_path());
  // Still serving.
  v1::ListJobsResponse resp;
  grpc::ClientContext ctx;
  Authorize(&ctx, "");
  EXPECT_TRUE(cal.ListJobs(&ctx, v1::ListJobsRequest(), &resp).ok());
  EXPECT_EQ(resp.jobs_size(), 0);  // nothing bad was queued
}

TEST_F(ServiceTest, TokensAreCheckedByRole) {
  std::vector<std::string> flags = kFastLeases;
  flags.insert(flags.end(), {"--client-token", "ctok", "--worker-token", "wtok"});
  ASSERT_NO_FATAL_FAILURE(StartCoordinator(flags));
  auto list = [&](const std::string& token) {
    v1::ListJobsResponse resp;
    grpc::ClientContext ctx;
    Authorize(&ctx, token);
    return clients_->calibration->ListJobs(&ctx, v1::ListJobsRequest(), &resp).error_code();
  };
  auto reg = [&](const std::string& token) {
    v1::RegisterWorkerRequest req;
    req.set_worker_id("w1");
    req.mutable_capabilities()->set_backend(v1::BACKEND_CPU);
    req.mutable_capabilities()->set_max_batch(1);
    v1::RegisterWorkerResponse resp;
    grpc::ClientContext ctx;
    Authorize(&ctx, token);
    return clients_->worker->RegisterWorker(&ctx, req, &resp).error_code();
  };
  EXPECT_EQ(list(""), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(list("nope"), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(list("wtok"), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(list("ctok"), grpc::StatusCode::OK);
  EXPECT_EQ(reg(""), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(reg("ctok"), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(reg("wtok"), grpc::StatusCode::OK);

  // The worker binary with a refused token exits 7; the CLI likewise.
  auto w = StartWorker(coordinator_->address(), dir_.path(), "wbad", {"--token", "ctok"});
  EXPECT_EQ(w->Wait(seconds(15)), 7);
  std::string out, err;
  EXPECT_EQ(RunCli({"--server", coordinator_->address(), "jobs"}, dir_.path(), &out, &err), 7)
      << err;
  EXPECT_EQ(RunCli({"--server", coordinator_->address(), "--token", "ctok", "jobs"}, dir_.path(),
                   &out, &err),
            0)
      << err;
}

TEST_F(ServiceTest, CliSimulateEndToEnd) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  auto w = StartWorker(coordinator_->address(), dir_.path(), "wa");
  const std::string addr = coordinator_->address();
  std::string json;
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(TinySpec("cli", 2000), &json).ok());
  const std::string spec_path = dir_.File("spec.json");
  std::ofstream(spec_path) << json;
  const std::string out_dir = dir_.File("out");
  std::string out, err;
  ASSERT_EQ(RunCli({"--server", addr, "simulate", spec_path, "--out", out_dir, "--name", "cli-job"},
                   dir_.path(), &out, &err),
            0)
      << err;
  for (const char* f : {"curve.csv", "bond_stats.csv", "summary.json"}) {
    EXPECT_TRUE(std::filesystem::exists(out_dir + "/" + f)) << f;
  }
  // 2000 steps of 1 us; summary.json is protobuf JSON of the run facts (uint64 as a string).
  EXPECT_NE(ReadFile(out_dir + "/summary.json").find("\"steps\":\"2000\""), std::string::npos)
      << ReadFile(out_dir + "/summary.json");
  EXPECT_EQ(Count("SELECT COUNT(*) FROM results"), 1);

  // Read commands, table and JSON.
  ASSERT_EQ(RunCli({"--server", addr, "jobs", "--json"}, dir_.path(), &out, &err), 0) << err;
  // The CLI's JSON is for jq: numbers as numbers, states as `--state` takes them.
  google::protobuf::Struct listed;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(out, &listed).ok()) << out;
  const auto& jobs = listed.fields().at("jobs").list_value();
  ASSERT_EQ(jobs.values_size(), 1);
  const auto& job = jobs.values(0).struct_value().fields();
  EXPECT_EQ(job.at("name").string_value(), "cli-job");
  EXPECT_EQ(job.at("state").string_value(), "succeeded");
  EXPECT_EQ(job.at("attempts").number_value(), 1.0);
  const std::string job_id = job.at("id").string_value();
  ASSERT_EQ(RunCli({"--server", addr, "job", job_id}, dir_.path(), &out, &err), 0);
  EXPECT_NE(out.find("SUCCEEDED"), std::string::npos) << out;
  ASSERT_EQ(RunCli({"--server", addr, "workers"}, dir_.path(), &out, &err), 0);
  EXPECT_NE(out.find("wa"), std::string::npos) << out;
  ASSERT_EQ(RunCli({"--server", addr, "jobs", "--state", "queued"}, dir_.path(), &out, &err), 0);
  EXPECT_EQ(out.find("cli-job"), std::string::npos) << out;  // it is not queued

  // Exit codes: 8 no such job, 3 bad spec (nothing submitted), 2 usage, 6 unreachable,
  // 5 cancelled (--no-wait submit, cancel, then wait on a second simulate is not needed:
  // cancel of a queued job is immediate and `job` shows it).
  EXPECT_EQ(RunCli({"--server", addr, "job", "no-such-job"}, dir_.path(), &out, &err), 8) << err;
  v1::SimulationSpec bad = TinySpec("bad", 10);
  bad.mutable_scene()->mutable_particles(0)->set_radius_m(-1);
  json.clear();  // MessageToJsonString appends
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(bad, &json).ok());
  std::ofstream(dir_.File("bad.json")) << json;
  EXPECT_EQ(RunCli({"--server", addr, "simulate", dir_.File("bad.json"), "--out", dir_.File("o2")},
                   dir_.path(), &out, &err),
            3);
  EXPECT_NE(err.find("radius_m"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(dir_.File("o2")));
  EXPECT_EQ(RunCli({"--server", addr, "frobnicate"}, dir_.path(), &out, &err), 2);
  EXPECT_EQ(RunCli({"--server", addr, "jobs", "--bogus"}, dir_.path(), &out, &err), 2);
  EXPECT_EQ(RunCli({"--server", "127.0.0.1:1", "jobs"}, dir_.path(), &out, &err), 6);
  // Issue 7 item 9: simulate against an unreachable coordinator exits 6 with the one-line
  // diagnosis of the reachability check (refused: reported after 1.5 s), not after retrying
  // the submission for ~3 s and sleeping another 3.2 s.
  EXPECT_EQ(RunCli({"--server", "127.0.0.1:1", "simulate", spec_path, "--out", dir_.File("o3")},
                   dir_.path(), &out, &err),
            6)
      << err;
  EXPECT_NE(err.find("cannot reach the coordinator at 127.0.0.1:1 within 1.5 s"), std::string::npos)
      << err;
  EXPECT_EQ(Count("SELECT COUNT(*) FROM jobs"), 1);
}

TEST_F(ServiceTest, CliCancelEndsAWaitingSimulateWithExitCodeFive) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  // The worker holds the job mid-run until the cancel arrives, whatever the machine's speed.
  auto w = StartWorker(coordinator_->address(), dir_.path(), "wa",
                       {"--fault-stall-on-job-name", "long"});
  const std::string addr = coordinator_->address();
  std::string json;
  ASSERT_TRUE(
      google::protobuf::util::MessageToJsonString(TinySpec("long", BPMCAL_ITEST_LONG_STEPS), &json)
          .ok());
  std::ofstream(dir_.File("long.json")) << json;
  Process simulate(BPMCAL_CLI_BIN,
                   {"--server", addr, "simulate", dir_.File("long.json"), "--out", dir_.File("o")},
                   dir_.File("simulate.log"));
  // Wait until the job runs (progress reported), then cancel it with the CLI.
  std::string id;
  ASSERT_TRUE(Eventually(
      [&] {
        v1::ListJobsResponse resp;
        grpc::ClientContext ctx;
        Authorize(&ctx, "");
        if (!clients_->calibration->ListJobs(&ctx, v1::ListJobsRequest(), &resp).ok() ||
            resp.jobs_size() != 1) {
          return false;
        }
        id = resp.jobs(0).id();
        return resp.jobs(0).progress().steps() > 0;
      },
      seconds(60)));
  std::string out, err;
  ASSERT_EQ(RunCli({"--server", addr, "cancel", id}, dir_.path(), &out, &err), 0) << err;
  EXPECT_NE(out.find(id), std::string::npos) << out;
  EXPECT_EQ(simulate.Wait(std::chrono::milliseconds(20000)), 5)
      << ReadFile(dir_.File("simulate.log"));
  EXPECT_NE(ReadFile(dir_.File("simulate.log")).find("CANCELLED"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir_.File("o")));  // nothing written for a cancelled job
  EXPECT_TRUE(w->Running());
}

}  // namespace
}  // namespace bpmcal::itest
