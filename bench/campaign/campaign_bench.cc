// Coordinator overhead per campaign trial, without simulation: a real SqliteStore (WAL,
// synchronous=FULL for trial records), JobQueue and CampaignEngine in one process, and an
// in-process fake worker that completes every job at once with a 200-point curve. A grid
// campaign of N+1 points with max_evaluations = N runs N trials; then the campaign is marked
// running again and a fresh engine replays all N recorded trials at start-up (no dispatch).
//
// Usage: bpmcal_bench_campaign [--trials N] [--poll-ms P] [--concurrency C] [--dir D]
// (--concurrency: grid points per round, optimizer.concurrency; default 1, one trial at a time)
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include "absl/strings/numbers.h"
#include "server/campaign/engine.h"
#include "server/store/campaign_store.h"
#include "server/store/sqlite_store.h"

using namespace bpmcal;
using namespace bpmcal::server;
using Clock_ = std::chrono::steady_clock;

namespace {

v1::CampaignSpec Spec(int trials, int concurrency) {
  v1::CampaignSpec spec;
  v1::Parameter* p = spec.add_parameters();
  p->set_name("E");
  p->set_path("scene.materials[0].youngs_modulus_pa");
  p->set_lower(1e6);
  p->set_upper(2e6);
  p->set_start(1e6);
  v1::CampaignExperiment* x = spec.add_experiments();
  x->mutable_experiment()->set_id("e");
  for (int k = 0; k < 200; ++k) {
    x->mutable_experiment()->mutable_curve()->add_x(k * 1e-6);
    x->mutable_experiment()->mutable_curve()->add_mean(k * 1e-3);
  }
  x->mutable_scenario()->mutable_scene()->add_materials();
  x->mutable_scenario()->mutable_scenario()->mutable_compaction()->set_piston_velocity_m_s(1e-3);
  spec.mutable_optimizer()->set_algorithm(v1::ALGORITHM_GRID);
  spec.mutable_optimizer()->set_grid_points(trials + 1);
  spec.mutable_optimizer()->set_concurrency(concurrency);  // trials per round
  spec.mutable_stop()->set_max_evaluations(trials);
  return spec;
}

bool WaitEnded(CampaignStore& cs, const std::string& id) {
  for (;;) {
    auto c = cs.GetCampaign(id);
    if (!c.ok() || !c->has_value()) return false;
    const v1::CampaignState s = (*c)->state;
    if (s == v1::CAMPAIGN_STATE_SUCCEEDED) return true;
    if (s == v1::CAMPAIGN_STATE_FAILED || s == v1::CAMPAIGN_STATE_CANCELLED) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace

int main(int argc, char** argv) {
  int trials = 1000;
  int64_t poll_ms = 20;
  int concurrency = 1;
  std::string dir = std::filesystem::temp_directory_path() / "bpmcal_bench_campaign";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string f = argv[i];
    if (f == "--trials") (void)absl::SimpleAtoi(argv[i + 1], &trials);
    if (f == "--poll-ms") (void)absl::SimpleAtoi(argv[i + 1], &poll_ms);
    if (f == "--concurrency") (void)absl::SimpleAtoi(argv[i + 1], &concurrency);
    if (f == "--dir") dir = argv[i + 1];
  }
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string db = dir + "/bench.db";
  SystemClock clock;
  v1::SimulationResult result;
  for (int k = 0; k < 400; ++k) {
    v1::CurvePoint* p = result.add_curve();
    p->set_displacement_m(k * 0.5e-6);
    p->set_piston_force_n(k * 0.4e-3);
  }
  auto shared = std::make_shared<const v1::SimulationResult>(result);

  double run_s = 0, replay_s = 0;
  std::string id;
  {
    auto store = SqliteStore::Open(db);
    if (!store.ok()) return 1;
    auto queue = JobQueue::Create(store->get(), &clock, QueueOptions{});
    if (!queue.ok()) return 1;
    WorkerRecord w;
    w.id = "fake";
    w.capabilities.set_max_batch(16);
    (void)(*queue)->RegisterWorker(w);
    std::atomic<bool> stop{false};
    std::thread worker([&] {
      while (!stop) {
        auto leases = (*queue)->Acquire("fake", 16, 50);
        if (!leases.ok()) break;
        for (const LeaseGrant& g : *leases)
          (void)(*queue)->Complete("fake", g.job.lease_id, shared);
      }
    });
    campaign::CampaignEngine engine(queue->get(), store->get(), &clock, {poll_ms});
    const auto t0 = Clock_::now();
    auto created = engine.Create(Spec(trials, concurrency), v1::JobRequirements());
    if (!created.ok()) return 1;
    id = *created;
    CampaignStore cs(store->get());
    if (!WaitEnded(cs, id)) return 2;
    run_s = std::chrono::duration<double>(Clock_::now() - t0).count();
    engine.Shutdown();
    stop = true;
    (*queue)->Shutdown();
    worker.join();
    // Replay: mark it running again; a fresh engine must answer all recorded points.
    if (!cs.UpdateState(id, v1::CAMPAIGN_STATE_RUNNING, "", "", clock.NowMs()).ok()) return 3;
  }
  {
    auto store = SqliteStore::Open(db);
    if (!store.ok()) return 1;
    auto queue = JobQueue::Create(store->get(), &clock, QueueOptions{});
    if (!queue.ok()) return 1;
    CampaignStore cs(store->get());
    campaign::CampaignEngine engine(queue->get(), store->get(), &clock, {poll_ms});
    const auto t0 = Clock_::now();
    if (!engine.ResumeAll().ok() || !WaitEnded(cs, id)) return 4;
    replay_s = std::chrono::duration<double>(Clock_::now() - t0).count();
    auto n = cs.ListTrials(id);
    if (!n.ok() || static_cast<int>(n->size()) != trials) return 5;
  }
  std::printf(
      "trials %d, poll %lld ms, %d per round: run %.3f s = %.2f ms per trial (dispatch, wait, "
      "score, record)\n",
      trials, static_cast<long long>(poll_ms), concurrency, run_s, 1e3 * run_s / trials);
  std::printf("replay of %d recorded trials at start-up: %.3f s = %.3f ms per trial\n", trials,
              replay_s, 1e3 * replay_s / trials);
  std::filesystem::remove_all(dir);
  return 0;
}
