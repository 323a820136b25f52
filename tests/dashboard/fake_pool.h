// An in-process coordinator (real SqliteStore, JobQueue, CampaignEngine) with the dashboard on
// a free loopback port, and a fake worker thread that answers every job with a curve it
// computes from the job's spec: piston force F = E x at displacement x (E = the first
// material's Young's modulus, so a campaign over E has an objective known by hand), and bond
// states that change at known displacements. Used by the dashboard's endpoint tests.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "bpmcal/v1/campaign.pb.h"
#include "server/http/dashboard_server.h"
#include "server/service/coordinator_server.h"
#include "tests/testing/temp_dir.h"

namespace bpmcal::dashboard_test {

inline constexpr char kClientToken[] = "client-secret";
inline constexpr char kViewToken[] = "view-secret";
inline constexpr char kWorkerToken[] = "worker-secret";
inline constexpr double kJobWallS = 2.0;  // RunFacts.wall_time_s of every fake result

// Experimental x [m] of the test campaign and its mean F = 2e6 * x [N] (20, 40, 60, 80).
inline constexpr double kTrueModulus = 2e6;

// One free parameter E (scene.materials[0].youngs_modulus_pa, linear, [1e6, 3e6]) on a grid of
// 3 points (1e6, 2e6, 3e6); one single-bead experiment "bead" with x = 1..4 x 1e-5 m, mean
// 2e6 x, std 1 N.
v1::CampaignSpec GridSpec();

class FakePool {
 public:
  // How the worker starts: taking and completing jobs, taking none, or holding each job it
  // takes (SetWorking / SetHolding change it later; set here, nothing is taken before).
  enum class Start { kWorking, kIdle, kHolding };
  // `tokens`: the dashboard's (empty = open). Fails the test (ADD_FAILURE) on a start error.
  explicit FakePool(server::http::HttpTokens tokens, Start start = Start::kWorking);
  ~FakePool();

  // The worker takes jobs only while enabled (initially enabled).
  void SetWorking(bool on);
  // While holding, the worker reports progress 0.5 (at 1000 steps/s) for the job it took and
  // completes it only once released.
  void SetHolding(bool on);
  int http_port() const { return dashboard_->port(); }
  server::CoordinatorServer& server() { return *server_; }
  server::campaign::CampaignEngine& engine() { return *server_->campaigns(); }

 private:
  void WorkerLoop();

  test_util::TempDir dir_;
  std::unique_ptr<server::CoordinatorServer> server_;
  std::unique_ptr<server::http::DashboardServer> dashboard_;
  std::thread worker_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool working_ = true;   // guarded by mu_
  bool holding_ = false;  // guarded by mu_
  bool stop_ = false;     // guarded by mu_
};

}  // namespace bpmcal::dashboard_test
