// bpmcal-coordinator as a real process: port file, SIGTERM exit 0, kill -9 and restart with
// leases in the database, refusal of a newer schema (exit 3: database) and of an open listen
// address without tokens (exit 2: usage). Lease 1 s so the whole file runs in a few seconds.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "bpmcal/v1/service.grpc.pb.h"
#include "grpcpp/create_channel.h"
#include "gtest/gtest.h"
#include "server/flags.h"
#include "server/store/sqlite_util.h"
#include "tests/testing/temp_dir.h"

namespace bpmcal::server {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

class CoordinatorProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = tmp_.path();
    db_ = (dir_ / "c.db").string();
  }
  void TearDown() override {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (HasFailure()) std::fprintf(stderr, "coordinator stderr:\n%s\n", ReadStderr().c_str());
  }

  // Starts the coordinator; returns its pid. stderr goes to dir_/stderr.
  pid_t Spawn(std::vector<std::string> args) {
    args.insert(args.begin(), BPMCAL_COORDINATOR_PATH);
    const std::string err = (dir_ / "stderr").string();
    pid_t pid = fork();
    if (pid == 0) {
      freopen(err.c_str(), "w", stderr);
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    return pid;
  }

  // Waits for the child to exit; returns its exit status, or -1 on timeout/signal.
  static int WaitExit(pid_t pid, milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      int status = 0;
      if (waitpid(pid, &status, WNOHANG) == pid)
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      std::this_thread::sleep_for(milliseconds(10));
    }
    return -1;
  }

  // Starts a coordinator on a free port and waits for its port file.
  void StartServing() {
    const std::string port_file = (dir_ / "port").string();
    fs::remove(port_file);
    pid_ = Spawn({"--db", db_, "--listen", "127.0.0.1:0", "--port-file", port_file,
                  "--lease-seconds", "1", "--log-level", "warn"});
    for (int i = 0; i < 1000 && !fs::exists(port_file); ++i)
      std::this_thread::sleep_for(milliseconds(10));
    ASSERT_TRUE(fs::exists(port_file)) << "no port file after 10 s";
    std::ifstream in(port_file);
    int port = 0;
    in >> port;
    ASSERT_GT(port, 0);
    auto channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(port),
                                       grpc::InsecureChannelCredentials());
    client_ = v1::CalibrationService::NewStub(channel);
    worker_ = v1::WorkerService::NewStub(channel);
  }

  static std::unique_ptr<grpc::ClientContext> Ctx() {
    auto ctx = std::make_unique<grpc::ClientContext>();
    ctx->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    return ctx;
  }

  std::string ReadStderr() {
    std::ifstream in(dir_ / "stderr");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

  test_util::TempDir tmp_{"bpmcal-process-test"};  // removed with its files after the test
  fs::path dir_;
  std::string db_;
  pid_t pid_ = -1;
  std::unique_ptr<v1::CalibrationService::Stub> client_;
  std::unique_ptr<v1::WorkerService::Stub> worker_;
};

TEST_F(CoordinatorProcessTest, ServesAndStopsCleanlyOnSigterm) {
  StartServing();
  v1::ListJobsResponse jobs;
  ASSERT_TRUE(client_->ListJobs(Ctx().get(), {}, &jobs).ok());
  kill(pid_, SIGTERM);
  // Idle connected client (client_) must not delay the exit (gRPC alone waits for it).
  EXPECT_EQ(WaitExit(pid_, milliseconds(3000)), 0);
  pid_ = -1;
  auto db = OpenDb(db_, SQLITE_OPEN_READONLY, 1000);
  ASSERT_TRUE(db.ok());
  EXPECT_EQ(*QueryInt(db->get(),
                      "SELECT count(*) FROM pragma_integrity_check "
                      "WHERE integrity_check = 'ok'"),
            1);
}

TEST_F(CoordinatorProcessTest, LeaseExpiresAfterKillNineAndRestart) {
  StartServing();
  v1::SubmitSimulationRequest sub;
  auto* spec = sub.mutable_spec();
  auto* material = spec->mutable_scene()->add_materials();
  material->set_youngs_modulus_pa(1e9);
  material->set_density_kg_m3(1000);
  spec->mutable_scene()->mutable_particle_contact()->set_restitution(0.5);
  spec->mutable_scene()->add_particles()->set_radius_m(1e-3);
  spec->mutable_scenario()->set_time_step_s(1e-7);
  spec->mutable_scenario()->mutable_dynamic()->set_end_time_s(1e-6);
  v1::SubmitSimulationResponse job;
  ASSERT_TRUE(client_->SubmitSimulation(Ctx().get(), sub, &job).ok());
  v1::RegisterWorkerRequest reg;
  reg.set_worker_id("w1");
  reg.mutable_capabilities()->set_backend(v1::BACKEND_CPU);
  v1::RegisterWorkerResponse reg_resp;
  ASSERT_TRUE(worker_->RegisterWorker(Ctx().get(), reg, &reg_resp).ok());
  v1::AcquireJobRequest acq;
  acq.set_worker_id("w1");
  acq.set_max_jobs(1);
  v1::AcquireJobResponse leases;
  ASSERT_TRUE(worker_->AcquireJob(Ctx().get(), acq, &leases).ok());
  ASSERT_EQ(leases.leases_size(), 1);
  // A heartbeat (waited for: its commit is in the database) before the crash.
  v1::HeartbeatRequest hb;
  hb.set_worker_id("w1");
  hb.set_lease_id(leases.leases(0).lease_id());
  v1::HeartbeatResponse hb_resp;
  ASSERT_TRUE(worker_->Heartbeat(Ctx().get(), hb, &hb_resp).ok());
  ASSERT_TRUE(hb_resp.lease_valid());

  kill(pid_, SIGKILL);
  waitpid(pid_, nullptr, 0);
  StartServing();  // same database
  // The lease (1 s) outlived the crash; the restarted coordinator expires it from the DB.
  std::this_thread::sleep_for(milliseconds(1300));
  v1::GetJobRequest get;
  get.set_id(job.job().id());
  v1::GetJobResponse got;
  ASSERT_TRUE(client_->GetJob(Ctx().get(), get, &got).ok());
  EXPECT_EQ(got.job().state(), v1::JOB_STATE_QUEUED);
  EXPECT_EQ(got.job().attempts(), 1u);
  EXPECT_EQ(got.job().error(), "lease expired (worker w1)");
  // The worker registered before the crash is still known (persisted): it can acquire again.
  ASSERT_TRUE(worker_->AcquireJob(Ctx().get(), acq, &leases).ok());
  ASSERT_EQ(leases.leases_size(), 1);
  EXPECT_EQ(leases.leases(0).attempt(), 2u);
}

TEST_F(CoordinatorProcessTest, RefusesANewerSchemaWithExitThree) {
  {
    auto db = OpenDb(db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, 1000);
    ASSERT_TRUE(db.ok());
    ASSERT_TRUE(Exec(db->get(), "PRAGMA user_version = 999").ok());
  }
  pid_t pid = Spawn({"--db", db_});
  EXPECT_EQ(WaitExit(pid, milliseconds(5000)), kCoordinatorExitDatabase);
  EXPECT_NE(ReadStderr().find("schema version 999 is newer"), std::string::npos) << ReadStderr();
}

TEST_F(CoordinatorProcessTest, RefusesAnOpenAddressWithoutTokens) {
  pid_t pid = Spawn({"--db", db_, "--listen", "0.0.0.0:0"});
  EXPECT_EQ(WaitExit(pid, milliseconds(5000)), kCoordinatorExitUsage);
  EXPECT_NE(ReadStderr().find("not a loopback address"), std::string::npos) << ReadStderr();
  EXPECT_FALSE(fs::exists(db_));  // refused before touching the database
}

}  // namespace
}  // namespace bpmcal::server
