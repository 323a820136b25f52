// Common fixture: a temp folder, its database, one coordinator with short leases, and logs
// printed when a test fails.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "tests/integration/harness.h"

namespace bpmcal::itest {

// Lease 1.5 s, heartbeat every 200 ms, long poll capped at 1 s: expiries happen within
// seconds so the suite stays fast.
inline const std::vector<std::string> kFastLeases = {
    "--lease-seconds", "1.5", "--heartbeat-ms", "200", "--max-wait-ms", "1000"};

class ServiceTest : public ::testing::Test {
 protected:
  void TearDown() override {
    if (HasFailure()) {
      for (const auto& entry : std::filesystem::directory_iterator(dir_.path())) {
        if (entry.path().extension() == ".log" || entry.path().extension() == ".err") {
          std::string text = ReadFile(entry.path());
          if (text.size() > 6000) text = "..." + text.substr(text.size() - 6000);
          std::cerr << "==== " << entry.path().filename() << " ====\n" << text << "\n";
        }
      }
    }
  }
  // Starts (or restarts, on `port`) the coordinator on db(); asserts it is serving.
  void StartCoordinator(std::vector<std::string> flags = kFastLeases, int port = 0) {
    coordinator_ = std::make_unique<Coordinator>(db(), dir_.path(), flags, port);
    std::string why;
    ASSERT_TRUE(coordinator_->WaitReady(&why)) << why;
    clients_ = std::make_unique<Clients>(coordinator_->address());
  }
  std::string db() const { return dir_.File("bpmcal.db"); }
  int64_t Count(const std::string& sql) {
    auto n = QueryInt(db(), sql);
    EXPECT_TRUE(n.ok()) << n.status();
    return n.ok() ? *n : -1;
  }
  int64_t ResultRows(const std::string& job_id) {
    return Count("SELECT COUNT(*) FROM results WHERE job_id = '" + job_id + "'");
  }

  TempDir dir_;
  std::unique_ptr<Coordinator> coordinator_;
  std::unique_ptr<Clients> clients_;
};

}  // namespace bpmcal::itest
