// The coordinator's command line (server/flags.h): the contract tests and deployments use.
#include "server/flags.h"

#include <cstdlib>
#include <vector>

#include "common/net/default_address.h"
#include "gtest/gtest.h"

namespace bpmcal::server {
namespace {

absl::StatusOr<CoordinatorFlags> Parse(std::vector<std::string> args) {
  args.insert(args.begin(), "bpmcal-coordinator");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return ParseCoordinatorFlags(static_cast<int>(argv.size()), argv.data());
}

class FlagsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    unsetenv("BPMCAL_CLIENT_TOKEN");
    unsetenv("BPMCAL_WORKER_TOKEN");
    unsetenv("BPMCAL_DB");
    unsetenv("BPMCAL_LISTEN");
  }
  void TearDown() override { SetUp(); }
};

TEST_F(FlagsTest, DatabaseAndListenAddressFromTheEnvironmentFlagsWin) {
  setenv("BPMCAL_DB", "/var/lib/bpmcal/env.db", 1);
  setenv("BPMCAL_LISTEN", "127.0.0.1:7411", 1);
  auto f = Parse({});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->db, "/var/lib/bpmcal/env.db");
  EXPECT_EQ(f->listen, "127.0.0.1:7411");
  auto g = Parse({"--db", "flag.db", "--listen", "127.0.0.1:0"});
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_EQ(g->db, "flag.db");
  EXPECT_EQ(g->listen, "127.0.0.1:0");
  // An open address from the environment still needs the tokens.
  setenv("BPMCAL_LISTEN", "0.0.0.0:7400", 1);
  EXPECT_FALSE(Parse({}).ok());
}

TEST_F(FlagsTest, VersionLogLevelsAndStrayArguments) {
  auto v = Parse({"--version"});
  ASSERT_TRUE(v.ok());
  EXPECT_TRUE(v->version);
  // One set of --log-level values for the coordinator and the worker.
  for (const char* level : {"debug", "info", "warn", "error"}) {
    auto f = Parse({"--db", "x", "--log-level", level});
    ASSERT_TRUE(f.ok()) << level << ": " << f.status();
    EXPECT_EQ(f->log_level, level);
  }
  EXPECT_FALSE(Parse({"--db", "x", "--log-level", "trace"}).ok());
  auto stray = Parse({"--db", "x", "extra"});
  ASSERT_FALSE(stray.ok());
  EXPECT_EQ(stray.status().message(), "unexpected argument 'extra'");
}

TEST_F(FlagsTest, DefaultsFollowTheDocumentedCommandLine) {
  auto f = Parse({"--db", "x.db"});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->listen, net::DefaultLocalAddress());  // the per-user socket: no tokens needed
  EXPECT_EQ(f->lease_seconds, 30.0);
  EXPECT_EQ(f->heartbeat_ms, 7500);  // lease / 4 = 30 s / 4
  EXPECT_EQ(f->max_attempts, 3u);
  EXPECT_EQ(f->max_wait_ms, 30000);
}

TEST_F(FlagsTest, FractionalLeaseAndEqualsSyntax) {
  auto f = Parse({"--db=x.db", "--lease-seconds=1.5", "--listen", "127.0.0.1:0"});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->lease_seconds, 1.5);
  EXPECT_EQ(f->heartbeat_ms, 375);  // 1500 ms / 4
}

TEST_F(FlagsTest, RejectsBadInputNamingTheFlag) {
  auto f = Parse({});
  EXPECT_EQ(f.status().message(), "--db: required (or BPMCAL_DB)");
  f = Parse({"--db", "x", "--lease-seconds", "abc"});
  EXPECT_EQ(f.status().message().rfind("--lease-seconds:", 0), 0u) << f.status();
  f = Parse({"--db", "x", "--bogus", "1"});
  EXPECT_NE(f.status().message().find("unknown flag --bogus"), std::string::npos);
  f = Parse({"--db"});
  EXPECT_EQ(f.status().message(), "--db: needs a value");
  f = Parse({"--db", "x", "--tls-cert", "c.pem"});
  EXPECT_FALSE(f.ok());  // a certificate without its key
}

TEST_F(FlagsTest, NonLoopbackListenRequiresBothTokens) {
  EXPECT_FALSE(Parse({"--db", "x", "--listen", "0.0.0.0:7400"}).ok());
  EXPECT_FALSE(Parse({"--db", "x", "--listen", "0.0.0.0:7400", "--client-token", "a"}).ok());
  EXPECT_TRUE(
      Parse({"--db", "x", "--listen", "0.0.0.0:7400", "--client-token", "a", "--worker-token", "b"})
          .ok());
  // Tokens from the environment count too.
  setenv("BPMCAL_CLIENT_TOKEN", "a", 1);
  setenv("BPMCAL_WORKER_TOKEN", "b", 1);
  auto f = Parse({"--db", "x", "--listen", "[::]:7400"});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->client_token, "a");
  // One token for both roles would make the roles meaningless.
  EXPECT_FALSE(Parse({"--db", "x", "--client-token", "same", "--worker-token", "same"}).ok());
}

// Issue 7 item 8: the system-wide unit serves every user of the host, so it passes
// --require-tokens: without both tokens it refuses even loopback and the Unix socket.
TEST_F(FlagsTest, RequireTokensRefusesAnyAddressWithoutBothTokens) {
  for (const char* listen : {"127.0.0.1:7400", "unix:/tmp/x.sock"}) {
    auto none = Parse({"--db", "x", "--listen", listen, "--require-tokens"});
    ASSERT_FALSE(none.ok()) << listen;
    EXPECT_EQ(none.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(none.status().message().find("--require-tokens"), std::string::npos);
    EXPECT_FALSE(
        Parse({"--db", "x", "--listen", listen, "--require-tokens", "--client-token", "a"}).ok());
    auto both = Parse({"--db", "x", "--listen", listen, "--require-tokens", "--client-token", "a",
                       "--worker-token", "b"});
    ASSERT_TRUE(both.ok()) << both.status();
    EXPECT_TRUE(both->require_tokens);
  }
  EXPECT_FALSE(Parse({"--db", "x", "--require-tokens=yes"}).ok());  // takes no value
  auto without = Parse({"--db", "x", "--listen", "127.0.0.1:7400"});
  ASSERT_TRUE(without.ok()) << without.status();  // loopback without tokens: allowed (warned)
  EXPECT_FALSE(without->require_tokens);
}

TEST_F(FlagsTest, LoopbackDetection) {
  EXPECT_TRUE(IsLoopbackAddress("127.0.0.1:7400"));
  EXPECT_TRUE(IsLoopbackAddress("127.1.2.3:0"));
  EXPECT_TRUE(IsLoopbackAddress("localhost:7400"));
  EXPECT_TRUE(IsLoopbackAddress("[::1]:7400"));
  EXPECT_FALSE(IsLoopbackAddress("0.0.0.0:7400"));
  EXPECT_FALSE(IsLoopbackAddress("[::]:7400"));
  EXPECT_FALSE(IsLoopbackAddress("10.0.0.5:7400"));
  EXPECT_FALSE(IsLoopbackAddress("127.0.0.1.evil.example:7400"));
}

}  // namespace
}  // namespace bpmcal::server
