// A coordinator site for the campaign tests (campaign_test.cc, bed_campaign_test.cc): its
// folder and database, start and kill -9, the CLI against it, read-only queries, and the trial
// sequence in full precision.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "google/protobuf/message.h"
#include "google/protobuf/util/json_util.h"
#include "tests/integration/fixture.h"
#include "tests/integration/harness.h"

namespace bpmcal::itest {

inline std::string WriteJson(const std::string& path, const google::protobuf::Message& m) {
  std::string json;
  EXPECT_TRUE(google::protobuf::util::MessageToJsonString(m, &json).ok());
  std::ofstream(path) << json;
  return path;
}

// One coordinator (with its folder and database) and the calls the tests make on it.
struct Site {
  TempDir dir;
  std::unique_ptr<Coordinator> coordinator;
  std::unique_ptr<Clients> clients;
  std::string db() const { return dir.File("bpmcal.db"); }
  void Start(int port = 0) {
    coordinator = std::make_unique<Coordinator>(db(), dir.path(), kFastLeases, port);
    std::string why;
    ASSERT_TRUE(coordinator->WaitReady(&why)) << why;
    clients = std::make_unique<Clients>(coordinator->address());
  }
  void Kill9() {
    coordinator->process().Signal(SIGKILL);
    ASSERT_EQ(coordinator->process().Wait(std::chrono::seconds(5)), 128 + SIGKILL);
  }
  int Cli(const std::vector<std::string>& args, std::string* out, std::string* err = nullptr) {
    std::vector<std::string> full = {"--server", coordinator->address()};
    full.insert(full.end(), args.begin(), args.end());
    std::string e;
    return RunCli(full, dir.path(), out, err ? err : &e, std::chrono::seconds(120));
  }
  int64_t Count(const std::string& sql) {
    auto n = QueryInt(db(), sql);
    EXPECT_TRUE(n.ok()) << n.status() << " " << sql;
    return n.ok() ? *n : -1;
  }
  std::string Text(const std::string& sql) {
    auto t = QueryText(db(), sql);
    return t.ok() ? *t : "";
  }
  int64_t FinishedTrials() {
    return Count("SELECT count(*) FROM trials WHERE status <> 'running'");
  }
  bool Ended() {
    const std::string s = Text("SELECT status FROM campaigns WHERE id = 'campaign-1'");
    return s == "succeeded" || s == "failed" || s == "cancelled";
  }
  void PrintLogsOnFailure() {
    if (!::testing::Test::HasFailure()) return;
    for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
      if (entry.path().extension() != ".log") continue;
      std::string text = ReadFile(entry.path());
      if (text.size() > 4000) text = "..." + text.substr(text.size() - 4000);
      std::cerr << "==== " << entry.path().filename() << " ====\n" << text << "\n";
    }
  }
  // The trial sequence in full precision (seq, state, objective, E_p bits, R²) and the point
  // hashes in seq order.
  std::string Sequence() {
    std::string csv;
    EXPECT_EQ(Cli({"campaign", "trials", "campaign-1", "--csv"}, &csv), 0);
    return csv + Text(
                     "SELECT group_concat(params_hash, ' ') FROM "
                     "(SELECT params_hash FROM trials ORDER BY seq)");
  }
};

}  // namespace bpmcal::itest
