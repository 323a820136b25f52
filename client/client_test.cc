// The CLI's pure parts: argument parsing, state names, progress bar, exit-code mapping.
#include <gtest/gtest.h>
#include <unistd.h>

#include <map>

#include "client/cli_args.h"
#include "client/exit_codes.h"
#include "client/format.h"
#include "client/json_out.h"
#include "client/spec_io.h"
#include "common/net/server_address.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"

namespace bpmcal::client {
namespace {
using net::NormalizeServerAddress;

absl::StatusOr<CliArgs> Parse(std::vector<std::string> args,
                              std::map<std::string, std::string> env = {}) {
  return ParseCliArgs(args, [env](const char* n) -> const char* {
    auto it = env.find(n);
    return it == env.end() ? nullptr : it->second.c_str();
  });
}

TEST(CliArgsTest, GlobalsFromFlagsThenEnvironmentThenDefault) {
  auto a = Parse({"jobs"});
  ASSERT_TRUE(a.ok());
  // Default: the coordinator's per-user socket (issue 7 item 8).
  EXPECT_EQ(a->server, "unix:/tmp/bpmcal-" + std::to_string(getuid()) + "/bpmcal.sock");
  EXPECT_EQ(Parse({"jobs"}, {{"XDG_RUNTIME_DIR", "/run/user/7"}})->server,
            "unix:/run/user/7/bpmcal.sock");
  EXPECT_EQ(a->token, "");
  auto b = Parse({"jobs"}, {{"BPMCAL_SERVER", "e:1"}, {"BPMCAL_TOKEN", "et"}});
  EXPECT_EQ(b->server, "e:1");
  EXPECT_EQ(b->token, "et");
  auto c = Parse({"jobs", "--server=f:2", "--token", "ft"}, {{"BPMCAL_SERVER", "e:1"}});
  EXPECT_EQ(c->server, "f:2");
  EXPECT_EQ(c->token, "ft");
}

TEST(CliArgsTest, FlagsMayComeBeforeOrAfterTheCommand) {
  auto a = Parse({"--json", "simulate", "spec.json", "--out", "d", "--no-wait"});
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->command, "simulate");
  EXPECT_EQ(a->positional, std::vector<std::string>{"spec.json"});
  EXPECT_EQ(a->Value("--out"), "d");
  EXPECT_TRUE(a->json);
  EXPECT_TRUE(a->no_wait);
}

TEST(CliArgsTest, ErrorsNameTheFlag) {
  auto a = Parse({"jobs", "--bogus"});
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("--bogus"), std::string::npos);
  auto b = Parse({"jobs", "--state"});
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("--state: needs a value"), std::string::npos);
  EXPECT_FALSE(Parse({}).ok());         // no command
  EXPECT_TRUE(Parse({"--help"}).ok());  // help needs none
  EXPECT_TRUE(Parse({"help"})->help);
}

TEST(FormatTest, StateNamesRoundTrip) {
  v1::JobState s;
  ASSERT_TRUE(ParseState("queued", &s));
  EXPECT_EQ(s, v1::JOB_STATE_QUEUED);
  ASSERT_TRUE(ParseState("JOB_STATE_FAILED", &s));
  EXPECT_EQ(s, v1::JOB_STATE_FAILED);
  EXPECT_FALSE(ParseState("sleeping", &s));
  EXPECT_FALSE(ParseState("unspecified", &s));
  // A live lease is shown, and accepted, as RUNNING; "leased" still parses.
  ASSERT_TRUE(ParseState("running", &s));
  EXPECT_EQ(s, v1::JOB_STATE_LEASED);
  ASSERT_TRUE(ParseState("leased", &s));
  EXPECT_EQ(s, v1::JOB_STATE_LEASED);
  EXPECT_EQ(StateName(v1::JOB_STATE_LEASED), "RUNNING");
  EXPECT_EQ(StateName(v1::JOB_STATE_SUCCEEDED), "SUCCEEDED");
}

TEST(FormatTest, ProgressBarFillsByFraction) {
  // 10 cells at fraction 0.45 -> 4 filled (floor), "45.0%".
  v1::Job job;
  job.set_state(v1::JOB_STATE_LEASED);
  job.mutable_progress()->set_fraction(0.45);
  EXPECT_EQ(ProgressLine(job, 10), "[####------]  45.0% RUNNING");
  job.mutable_progress()->set_fraction(1.7);  // clamped to 1
  job.mutable_progress()->set_model_time_s(0.002);
  EXPECT_EQ(ProgressLine(job, 4), "[####] 100.0% RUNNING t=2.000e-03 s");
}

TEST(ExitCodeTest, StatusCodesMapToDocumentedExitCodes) {
  EXPECT_EQ(ExitCodeFor(absl::OkStatus()), 0);
  EXPECT_EQ(ExitCodeFor(absl::InvalidArgumentError("x")), 3);
  EXPECT_EQ(ExitCodeFor(absl::UnavailableError("x")), 6);
  EXPECT_EQ(ExitCodeFor(absl::DeadlineExceededError("x")), 6);
  EXPECT_EQ(ExitCodeFor(absl::UnauthenticatedError("x")), 7);
  EXPECT_EQ(ExitCodeFor(absl::PermissionDeniedError("x")), 7);
  EXPECT_EQ(ExitCodeFor(absl::NotFoundError("x")), 8);
  EXPECT_EQ(ExitCodeFor(absl::InternalError("x")), 1);
}

TEST(CliArgsTest, ClientTokenVariableAndTheDeprecatedOldName) {
  auto a = Parse({"jobs"}, {{"BPMCAL_CLIENT_TOKEN", "new"}, {"BPMCAL_TOKEN", "old"}});
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->token, "new");
  EXPECT_TRUE(a->warnings.empty());
  auto b = Parse({"jobs"}, {{"BPMCAL_TOKEN", "old"}});
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->token, "old");
  ASSERT_EQ(b->warnings.size(), 1u);
  EXPECT_NE(b->warnings[0].find("BPMCAL_CLIENT_TOKEN"), std::string::npos);
}

TEST(CliArgsTest, VersionNeedsNoCommandAndSwitchesTakeNoValue) {
  auto v = Parse({"--version"});
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_TRUE(v->version);
  auto f = Parse({"fetch", "job-000001", "--out", "d", "--vtk"});
  ASSERT_TRUE(f.ok());
  EXPECT_TRUE(f->vtk);
  auto bad = Parse({"jobs", "--json=yes"});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(), "--json: takes no value");
}

TEST(ServerAddressTest, MissingPartsMeanTheDefaults) {
  EXPECT_EQ(*NormalizeServerAddress("coord"), "coord:7400");
  EXPECT_EQ(*NormalizeServerAddress("coord.example.org:7500"), "coord.example.org:7500");
  EXPECT_EQ(*NormalizeServerAddress(":7400"), "127.0.0.1:7400");
  EXPECT_EQ(*NormalizeServerAddress("7401"), "127.0.0.1:7401");
  EXPECT_EQ(*NormalizeServerAddress("10.0.0.5"), "10.0.0.5:7400");
  EXPECT_EQ(*NormalizeServerAddress("[::1]"), "[::1]:7400");
  EXPECT_EQ(*NormalizeServerAddress("[::1]:9"), "[::1]:9");
  EXPECT_EQ(*NormalizeServerAddress("::1"), "[::1]:7400");
  EXPECT_EQ(*NormalizeServerAddress("unix:/run/bpmcal.sock"), "unix:/run/bpmcal.sock");
  EXPECT_EQ(*NormalizeServerAddress("dns:///coord:7400"), "dns:///coord:7400");
}

TEST(ServerAddressTest, BadPortsAndEmptyAddressesAreRefusedNamingTheFlag) {
  for (const char* bad : {"", "coord:", "coord:http", "coord:0", "coord:65536", "99999", "[::1"}) {
    auto a = NormalizeServerAddress(bad);
    ASSERT_FALSE(a.ok()) << bad;
    EXPECT_EQ(a.status().code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_EQ(a.status().message().rfind("--server", 0), 0u) << a.status();
  }
}

TEST(JsonOutTest, NumbersAreNumbersAndEnumsAreTheCliWords) {
  v1::Job job;
  job.set_id("job-000007");
  job.set_state(v1::JOB_STATE_LEASED);
  job.set_created_unix_ms(1765788000123);  // int64: protobuf's JSON would quote it
  job.mutable_progress()->set_fraction(0.1);
  job.mutable_progress()->set_steps(18446744073709551615ull);
  job.mutable_requirements()->set_backend(v1::BACKEND_CPU);
  const std::string json = ToJson(job);
  EXPECT_NE(json.find("\"createdUnixMs\": 1765788000123,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"steps\": 18446744073709551615"), std::string::npos) << json;
  EXPECT_NE(json.find("\"fraction\": 0.1,"), std::string::npos) << json;  // shortest form
  EXPECT_NE(json.find("\"state\": \"running\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"backend\": \"cpu\""), std::string::npos) << json;
  // It is JSON: a generic parser reads it, and the numbers come back as numbers.
  google::protobuf::Struct parsed;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &parsed).ok()) << json;
  EXPECT_EQ(parsed.fields().at("createdUnixMs").kind_case(), google::protobuf::Value::kNumberValue);
  EXPECT_EQ(parsed.fields().at("createdUnixMs").number_value(), 1765788000123.0);
  EXPECT_EQ(parsed.fields().at("state").string_value(), "running");
  // The state word is one `jobs --state` accepts.
  v1::JobState state;
  ASSERT_TRUE(ParseState(parsed.fields().at("state").string_value(), &state));
  EXPECT_EQ(state, v1::JOB_STATE_LEASED);
}

TEST(JsonOutTest, EnumWordsStripTheTypePrefix) {
  EXPECT_EQ(EnumWord(*v1::StopReason_descriptor()->FindValueByNumber(v1::STOP_REASON_FORCE)),
            "force");
  EXPECT_EQ(EnumWord(*v1::JobState_descriptor()->FindValueByNumber(v1::JOB_STATE_SUCCEEDED)),
            "succeeded");
  EXPECT_EQ(EnumWord(*v1::Backend_descriptor()->FindValueByNumber(v1::BACKEND_CUDA)), "cuda");
}

TEST(FormatTest, JobsTableColumnsAreAsWideAsTheirValues) {
  v1::ListJobsResponse jobs;
  v1::Job* j = jobs.add_jobs();
  j->set_id("job-000001");
  j->set_name("coarse-aerogel");
  j->set_state(v1::JOB_STATE_QUEUED);
  const std::string table = JobsTable(jobs);
  // "ID" padded to the 10 characters of "job-000001", not to a 36-character UUID column.
  EXPECT_EQ(table.substr(0, 14), "ID          ST") << table;
  EXPECT_NE(table.find("\njob-000001  QUEUED "), std::string::npos) << table;
}

TEST(FormatTest, ResultSummaryHasStopReasonStepsWallTimeAndPeakForce) {
  v1::SimulationResult r;
  r.mutable_facts()->set_stop_reason(v1::STOP_REASON_FORCE);
  r.mutable_facts()->set_steps(143116);
  r.mutable_facts()->set_model_time_s(0.0286);
  r.mutable_facts()->set_wall_time_s(2.7);
  for (double f : {0.0, 12.5, 20.03, 19.0}) r.add_curve()->set_piston_force_n(f);
  EXPECT_DOUBLE_EQ(PeakPistonForce(r), 20.03);
  EXPECT_EQ(ResultSummaryLine(r),
            "stop force after 143116 steps, 0.0286 s model time, 2.7 s wall time, peak piston "
            "force 20.03 N");
  const std::string detail = ResultDetail(r);
  EXPECT_NE(detail.find("stop:      force\n"), std::string::npos) << detail;
  EXPECT_NE(detail.find("peak force: 20.03 N (piston)"), std::string::npos) << detail;
}

TEST(SpecIoTest, DefaultJobNamesAreNotAllSpec) {
  EXPECT_EQ(DefaultJobName("examples/coarse-aerogel/spec.json"), "coarse-aerogel");
  EXPECT_EQ(DefaultJobName("/data/runs/bead-07.json"), "bead-07");
  EXPECT_EQ(DefaultJobName("runs/./spec.json"), "runs");
  EXPECT_EQ(DefaultJobName("scene.json"), "scene");
}

}  // namespace
}  // namespace bpmcal::client
