#include "worker/flags.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <map>

namespace bpmcal::worker {
namespace {

absl::StatusOr<WorkerFlags> Parse(std::vector<std::string> args,
                                  std::map<std::string, std::string> env = {}) {
  return ParseWorkerFlags(args, [env](const char* name) -> const char* {
    auto it = env.find(name);
    return it == env.end() ? nullptr : it->second.c_str();
  });
}

TEST(WorkerFlagsTest, DefaultsAndEnvironment) {
  auto f = Parse({}, {{"BPMCAL_SERVER", "10.0.0.1:9000"}, {"BPMCAL_WORKER_TOKEN", "w"}});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->server, "10.0.0.1:9000");
  EXPECT_EQ(f->config.token, "w");
  EXPECT_EQ(f->config.max_batch, 0u);  // the backend's default (CPU 1, CUDA the SM count)
  EXPECT_EQ(f->config.worker_id, f->config.hostname + ":cpu");  // documented default
  // Default: the per-user socket (issue 7 item 8), in XDG_RUNTIME_DIR when set.
  auto g = Parse({});
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->server, "unix:/tmp/bpmcal-" + std::to_string(getuid()) + "/bpmcal.sock");
  auto h = Parse({}, {{"XDG_RUNTIME_DIR", "/run/user/1234"}});
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->server, "unix:/run/user/1234/bpmcal.sock");
}

TEST(WorkerFlagsTest, VtkBudgetInMiB) {
  // Default 64 MiB (docs/service.md); 0 = no snapshots uploaded; at most 1024.
  auto d = Parse({});
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->config.file_budget_bytes, size_t{64} << 20);
  auto z = Parse({"--vtk-mib", "0"});
  ASSERT_TRUE(z.ok());
  EXPECT_EQ(z->config.file_budget_bytes, 0u);
  auto one = Parse({"--vtk-mib=1"});
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->config.file_budget_bytes, 1048576u);
  auto big = Parse({"--vtk-mib", "1025"});
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.status().message().find("--vtk-mib"), std::string::npos);
}

TEST(WorkerFlagsTest, FlagsOverrideEnvironment) {
  auto f = Parse({"--server", "h:1", "--token=t2", "--id", "w7", "--max-batch", "4",
                  "--drain-seconds", "1.5", "--threads", "2"},
                 {{"BPMCAL_SERVER", "x:2"}, {"BPMCAL_WORKER_TOKEN", "t1"}});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->server, "h:1");
  EXPECT_EQ(f->config.token, "t2");
  EXPECT_EQ(f->config.worker_id, "w7");
  EXPECT_EQ(f->config.max_batch, 4u);
  EXPECT_EQ(f->config.drain.count(), 1500);  // 1.5 s in ms
  EXPECT_EQ(f->threads, 2);
}

TEST(WorkerFlagsTest, BatchSetsTheJobsOfOneAcquire) {
  auto f = Parse({"--batch", "8"}, {});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->config.max_batch, 8u);
  auto g = Parse({"--batch=1025"}, {});  // above the coordinator's cap of one acquire
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.status().message().find("--batch"), std::string::npos) << g.status();
}

TEST(WorkerFlagsTest, BadInputNamesTheFlag) {
  auto a = Parse({"--max-batch", "0"});
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("--max-batch"), std::string::npos) << a.status();
  auto b = Parse({"--frobnicate", "1"});
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("--frobnicate"), std::string::npos);
  auto c = Parse({"--drain-seconds", "-1"});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("--drain-seconds"), std::string::npos);
  auto d = Parse({"--server"});
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("needs a value"), std::string::npos);
}

TEST(WorkerFlagsTest, StrayArgumentsAreRefusedAndVersionIsAFlag) {
  // A positional word was once read as a flag name ("spec.json: needs a value").
  auto a = Parse({"spec.json"});
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().message(),
            "unexpected argument 'spec.json' (bpmcal-worker takes only flags)");
  auto b = Parse({"--threads", "2", "extra"});
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("'extra'"), std::string::npos);
  auto v = Parse({"--version"});
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_TRUE(v->version);
  for (const char* level : {"debug", "info", "warn", "error"}) {
    auto f = Parse({"--log-level", level});
    ASSERT_TRUE(f.ok()) << level;
    EXPECT_EQ(f->log_level, level);
  }
  EXPECT_FALSE(Parse({"--log-level", "warning"}).ok());
}

}  // namespace
}  // namespace bpmcal::worker
