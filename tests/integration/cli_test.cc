// The bpmcal CLI against a real coordinator and worker: getting results back (fetch, watch,
// job details), refused flag combinations, JSON for scripts, addresses, the stopped worker,
// and the TLS how-to of docs/service.md run as written.
#include <filesystem>
#include <fstream>

#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "tests/integration/fixture.h"

namespace bpmcal::itest {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

std::string WriteSpec(const v1::SimulationSpec& spec, const std::string& path) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::string json;
  EXPECT_TRUE(google::protobuf::util::MessageToJsonString(spec, &json).ok());
  std::ofstream(path) << json;
  return path;
}

google::protobuf::Struct ParseJsonObject(const std::string& text) {
  google::protobuf::Struct s;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(text, &s).ok()) << text;
  return s;
}

std::string FirstLine(const std::string& s) { return s.substr(0, s.find('\n')); }

TEST_F(ServiceTest, CliFetchWatchAndJobDetails) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  auto w = StartWorker(coordinator_->address(), dir_.path(), "wa");
  const std::string addr = coordinator_->address();
  // Named by its folder: examples keep every spec in a file called spec.json.
  const std::string spec_path = WriteSpec(TinySpec("", 2000), dir_.File("bead-7/spec.json"));
  std::string out, err;

  // --no-wait and --out together would silently drop --out: refused before submitting.
  EXPECT_EQ(RunCli({"--server", addr, "simulate", spec_path, "--no-wait", "--out", dir_.File("x")},
                   dir_.path(), &out, &err),
            2);
  EXPECT_NE(err.find("--no-wait"), std::string::npos) << err;
  EXPECT_EQ(Count("SELECT COUNT(*) FROM jobs"), 0);

  ASSERT_EQ(RunCli({"--server", addr, "simulate", spec_path, "--no-wait"}, dir_.path(), &out, &err),
            0)
      << err;
  const std::string id = FirstLine(out);
  ASSERT_FALSE(id.empty());
  EXPECT_EQ(GetJob(*clients_->calibration, id).name(), "bead-7");

  // watch ID: follows the job to its end, exit code by the final state.
  ASSERT_EQ(RunCli({"--server", addr, "watch", id, "--poll-ms", "50"}, dir_.path(), &out, &err), 0)
      << err;
  EXPECT_EQ(out, id + " SUCCEEDED\n");

  // fetch: the files simulate writes, spec.json included (the job's input, as submitted).
  const std::string got = dir_.File("fetched");
  ASSERT_EQ(RunCli({"--server", addr, "fetch", id, "--out", got}, dir_.path(), &out, &err), 0)
      << err;
  for (const char* f : {"curve.csv", "bond_stats.csv", "summary.json", "spec.json"}) {
    EXPECT_TRUE(std::filesystem::exists(got + "/" + f)) << f;
  }
  v1::SimulationSpec fetched_spec;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(ReadFile(got + "/spec.json"), &fetched_spec)
          .ok());
  EXPECT_EQ(fetched_spec.SerializeAsString(), TinySpec("", 2000).SerializeAsString());
  EXPECT_NE(ReadFile(got + "/summary.json").find("\"steps\":\"2000\""), std::string::npos);
  // A second fetch into the now non-empty folder: exit 9 unless --overwrite.
  EXPECT_EQ(RunCli({"--server", addr, "fetch", id, "--out", got}, dir_.path(), &out, &err), 9);
  EXPECT_EQ(
      RunCli({"--server", addr, "fetch", id, "--out", got, "--overwrite"}, dir_.path(), &out, &err),
      0)
      << err;
  // --vtk of a job whose spec asked for no snapshots: exit 8 with the reason and the
  // bpmcal-sim command that writes them, nothing written. (With snapshots:
  // tests/deploy/vtk_fetch_test.py.)
  EXPECT_EQ(RunCli({"--server", addr, "fetch", id, "--out", dir_.File("v"), "--vtk"}, dir_.path(),
                   &out, &err),
            8);
  EXPECT_NE(err.find("vtk_interval_s = 0"), std::string::npos) << err;
  EXPECT_NE(err.find("bpmcal-sim run"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(dir_.File("v")));

  // job ID: the finished job's facts. TinySpec stops on time after exactly 2000 steps.
  ASSERT_EQ(RunCli({"--server", addr, "job", id}, dir_.path(), &out, &err), 0) << err;
  EXPECT_NE(out.find("state:     SUCCEEDED"), std::string::npos) << out;
  EXPECT_NE(out.find("stop:      time\n"), std::string::npos) << out;
  EXPECT_NE(out.find("steps:     2000 "), std::string::npos) << out;
  EXPECT_NE(out.find("wall time: "), std::string::npos) << out;
  ASSERT_EQ(RunCli({"--server", addr, "job", id, "--json"}, dir_.path(), &out, &err), 0) << err;
  const google::protobuf::Struct detail = ParseJsonObject(out);
  const auto& facts = detail.fields().at("facts").struct_value().fields();
  EXPECT_EQ(facts.at("steps").number_value(), 2000.0);  // a number, not "2000"
  EXPECT_EQ(facts.at("stopReason").string_value(), "time");
  EXPECT_EQ(detail.fields().at("job").struct_value().fields().at("state").string_value(),
            "succeeded");

  // cancel of a finished job changes nothing and says so.
  ASSERT_EQ(RunCli({"--server", addr, "cancel", id}, dir_.path(), &out, &err), 0) << err;
  EXPECT_NE(err.find("already ended SUCCEEDED"), std::string::npos) << err;
  EXPECT_EQ(GetJob(*clients_->calibration, id).state(), v1::JOB_STATE_SUCCEEDED);

  // simulate writes spec.json too, like bpmcal-sim run.
  ASSERT_EQ(RunCli({"--server", addr, "simulate", spec_path, "--out", dir_.File("sim")},
                   dir_.path(), &out, &err),
            0)
      << err;
  EXPECT_TRUE(std::filesystem::exists(dir_.File("sim/spec.json")));

  // Stray arguments are usage errors; a trailing comma is a JSON error with its position.
  EXPECT_EQ(RunCli({"--server", addr, "jobs", "extra"}, dir_.path(), &out, &err), 2);
  std::ofstream(dir_.File("comma.json")) << "{\"scene\": {},\n \"scenario\": {},\n}";
  EXPECT_EQ(RunCli({"--server", addr, "simulate", dir_.File("comma.json"), "--out", dir_.File("c")},
                   dir_.path(), &out, &err),
            3);
  EXPECT_NE(err.find("line 3, column 1: trailing comma before '}'"), std::string::npos) << err;
}

TEST_F(ServiceTest, CliWatchAllFollowsRunningJobsAndFetchWaitsForTheEnd) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  // The worker holds "long" mid-run until it is cancelled, whatever the machine's speed.
  auto w = StartWorker(coordinator_->address(), dir_.path(), "wa",
                       {"--fault-stall-on-job-name", "long"});
  const std::string addr = coordinator_->address();
  const std::string id =
      Submit(*clients_->calibration, TinySpec("long", BPMCAL_ITEST_LONG_STEPS), "long");
  ASSERT_FALSE(id.empty());
  ASSERT_TRUE(Eventually([&] { return GetJob(*clients_->calibration, id).progress().steps() > 0; },
                         seconds(30)));
  std::string out, err;
  EXPECT_EQ(
      RunCli({"--server", addr, "fetch", id, "--out", dir_.File("f")}, dir_.path(), &out, &err),
      10);
  EXPECT_NE(err.find("is RUNNING"), std::string::npos) << err;

  Process watch(BPMCAL_CLI_BIN, {"--server", addr, "watch", "--poll-ms", "50"},
                dir_.File("watch.log"));
  ASSERT_TRUE(Eventually(
      [&] { return ReadFile(dir_.File("watch.log")).find(id + "  long  [") != std::string::npos; },
      seconds(30)));
  EXPECT_NE(ReadFile(dir_.File("watch.log")).find("RUNNING"), std::string::npos);
  ASSERT_EQ(RunCli({"--server", addr, "cancel", id}, dir_.path(), &out, &err), 0) << err;
  // The job's end is shown, and with no job left the watch ends by itself.
  EXPECT_EQ(watch.Wait(milliseconds(30000)), 0) << ReadFile(dir_.File("watch.log"));
  const std::string log = ReadFile(dir_.File("watch.log"));
  EXPECT_NE(log.find("CANCELLED"), std::string::npos) << log;
  EXPECT_NE(log.find("no queued or running jobs"), std::string::npos) << log;
  EXPECT_EQ(RunCli({"--server", addr, "watch", id}, dir_.path(), &out, &err), 5);
}

TEST_F(ServiceTest, ACleanlyStoppedWorkerIsShownStoppedAtOnce) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  auto w = StartWorker(coordinator_->address(), dir_.path(), "wa");
  const std::string addr = coordinator_->address();
  std::string out, err;
  ASSERT_TRUE(Eventually(
      [&] {
        return RunCli({"--server", addr, "workers"}, dir_.path(), &out, &err) == 0 &&
               out.find("alive") != std::string::npos;
      },
      seconds(30)));
  w->Signal(SIGTERM);
  ASSERT_EQ(w->Wait(milliseconds(30000)), 0);
  // Within the 1.5 s lease it would still count as alive by silence; the goodbye says stopped.
  ASSERT_EQ(RunCli({"--server", addr, "workers", "--json"}, dir_.path(), &out, &err), 0) << err;
  const google::protobuf::Struct listed = ParseJsonObject(out);
  const auto& workers = listed.fields().at("workers").list_value();
  ASSERT_EQ(workers.values_size(), 1);
  const auto& fields = workers.values(0).struct_value().fields();
  EXPECT_FALSE(fields.at("alive").bool_value());
  EXPECT_TRUE(fields.at("stopped").bool_value());
  ASSERT_EQ(RunCli({"--server", addr, "workers"}, dir_.path(), &out, &err), 0) << err;
  EXPECT_NE(out.find("wa  stopped"), std::string::npos) << out;
  EXPECT_NE(ReadFile(w->log_path()).find("event=unregistered"), std::string::npos);
}

TEST_F(ServiceTest, ServerAddressesWithoutHostOrPortAndTheUnreachableHint) {
  ASSERT_NO_FATAL_FAILURE(StartCoordinator());
  const std::string port = std::to_string(coordinator_->port());
  std::string out, err;
  EXPECT_EQ(RunCli({"--server", port, "jobs"}, dir_.path(), &out, &err), 0) << err;
  EXPECT_EQ(RunCli({"--server", ":" + port, "jobs"}, dir_.path(), &out, &err), 0) << err;
  EXPECT_EQ(RunCli({"--server", "localhost:" + port, "jobs"}, dir_.path(), &out, &err), 0) << err;
  // Nothing listens on port 1: one line, with the hint.
  EXPECT_EQ(RunCli({"--server", "127.0.0.1:1", "jobs"}, dir_.path(), &out, &err), 6);
  EXPECT_EQ(err,
            "bpmcal: cannot reach the coordinator at 127.0.0.1:1 within 1.5 s: is "
            "bpmcal-coordinator running on 127.0.0.1:1? (set --server or BPMCAL_SERVER; with "
            "TLS, --tls-ca)\n");
  EXPECT_EQ(RunCli({"--server", "host:http", "jobs"}, dir_.path(), &out, &err), 2);
}

TEST_F(ServiceTest, TlsHowToCertificatesWork) {
  // docs/service.md "TLS": the script's files, the coordinator and the CLI as documented.
  const std::string tls = dir_.File("tls");
  const std::string script = std::string(BPMCAL_SOURCE_DIR) + "/scripts/make-tls-certs.sh";
  Process make("/bin/sh", {script, tls, "localhost", "127.0.0.1"}, dir_.File("make-tls.log"));
  ASSERT_EQ(make.Wait(milliseconds(60000)), 0) << ReadFile(dir_.File("make-tls.log"));
  std::vector<std::string> flags = kFastLeases;
  flags.insert(flags.end(), {"--tls-cert", tls + "/server.pem", "--tls-key", tls + "/server.key"});
  ASSERT_NO_FATAL_FAILURE(StartCoordinator(flags));
  const std::string port = std::to_string(coordinator_->port());
  std::string out, err;
  EXPECT_EQ(RunCli({"--server", "localhost:" + port, "--tls-ca", tls + "/ca.pem", "jobs"},
                   dir_.path(), &out, &err),
            0)
      << err;
  EXPECT_EQ(RunCli({"--server", "127.0.0.1:" + port, "--tls-ca", tls + "/ca.pem", "jobs"},
                   dir_.path(), &out, &err),
            0)
      << err;
  // Plaintext against TLS cannot connect: reported as unreachable with the --tls-ca hint.
  EXPECT_EQ(RunCli({"--server", "localhost:" + port, "jobs"}, dir_.path(), &out, &err), 6);
  EXPECT_NE(err.find("--tls-ca"), std::string::npos) << err;
}

}  // namespace
}  // namespace bpmcal::itest
