// The coordinator's command line (server/flags.h): the contract tests and deployments use.
#include "server/flags.h"
#include "proto/default_address.h"

#include <cstdlib>
#include <vector>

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
  }
};

TEST_F(FlagsTest, DefaultsFollowTheDocumentedCommandLine) {
  auto f = Parse({"--db", "x.db"});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->listen, DefaultLocalAddress());  // the per-user socket: no tokens needed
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
  EXPECT_EQ(f.status().message(), "--db: required");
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
