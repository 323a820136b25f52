// The CLI's pure parts: argument parsing, state names, progress bar, exit-code mapping.
#include <gtest/gtest.h>
#include <unistd.h>

#include <map>

#include "client/cli_args.h"
#include "client/exit_codes.h"
#include "client/format.h"

namespace bpmcal::client {
namespace {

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
  EXPECT_FALSE(Parse({}).ok());                // no command
  EXPECT_TRUE(Parse({"--help"}).ok());          // help needs none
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
  EXPECT_EQ(StateName(v1::JOB_STATE_SUCCEEDED), "SUCCEEDED");
}

TEST(FormatTest, ProgressBarFillsByFraction) {
  // 10 cells at fraction 0.45 -> 4 filled (floor), "45.0%".
  v1::Job job;
  job.set_state(v1::JOB_STATE_LEASED);
  job.mutable_progress()->set_fraction(0.45);
  EXPECT_EQ(ProgressLine(job, 10), "[####------]  45.0% LEASED");
  job.mutable_progress()->set_fraction(1.7);  // clamped to 1
  job.mutable_progress()->set_model_time_s(0.002);
  EXPECT_EQ(ProgressLine(job, 4), "[####] 100.0% LEASED t=2.000e-03 s");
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

}  // namespace
}  // namespace bpmcal::client
