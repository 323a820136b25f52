#include "tests/dashboard/fake_pool.h"

#include "gtest/gtest.h"
#include "tests/testing/specs.h"

namespace bpmcal::dashboard_test {

v1::CampaignSpec GridSpec() {
  v1::CampaignSpec spec;
  spec.set_name("grid over E");
  v1::Parameter* p = spec.add_parameters();
  p->set_name("E");
  p->set_path("scene.materials[0].youngs_modulus_pa");
  p->set_lower(1e6);
  p->set_upper(3e6);
  p->set_start(2e6);
  v1::CampaignExperiment* ce = spec.add_experiments();
  v1::Experiment* e = ce->mutable_experiment();
  e->set_id("bead");
  e->set_kind(v1::EXPERIMENT_KIND_SINGLE_BEAD);
  for (int k = 1; k <= 4; ++k) {
    e->mutable_curve()->add_x(k * 1e-5);
    e->mutable_curve()->add_mean(kTrueModulus * k * 1e-5);
    e->mutable_curve()->add_std(1.0);
  }
  *ce->mutable_scenario() = test_util::OneParticleSpec();
  spec.mutable_optimizer()->set_algorithm(v1::ALGORITHM_GRID);
  spec.mutable_optimizer()->set_grid_points(3);
  return spec;
}

FakePool::FakePool(server::http::HttpTokens tokens, Start start)
    : dir_("bpmcal-dashboard"),
      working_(start != Start::kIdle),
      holding_(start == Start::kHolding) {
  auto store = server::SqliteStore::Open(dir_.File("db.sqlite"));
  if (!store.ok()) {
    ADD_FAILURE() << store.status();
    return;
  }
  server::ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.queue.lease_ms = 30000;
  auto s = server::CoordinatorServer::Start(std::move(*store), options);
  if (!s.ok()) {
    ADD_FAILURE() << s.status();
    return;
  }
  server_ = std::move(*s);
  server::http::DashboardOptions d;
  d.listen = "127.0.0.1:0";
  d.tokens = std::move(tokens);
  d.poll = std::chrono::milliseconds(50);
  auto started = server::http::DashboardServer::Start(d, server_->campaigns(), server_->queue(),
                                                      server_->store());
  if (!started.ok()) {
    ADD_FAILURE() << started.status();
    return;
  }
  dashboard_ = std::move(*started);
  server::WorkerRecord w;
  w.id = "fake-1";
  w.hostname = "testhost";
  w.capabilities.set_backend(v1::BACKEND_CPU);
  w.capabilities.set_device_name("fake device");
  w.capabilities.set_threads(2);
  w.capabilities.set_max_batch(1);
  if (auto r = server_->queue()->RegisterWorker(w); !r.ok()) ADD_FAILURE() << r.status();
  worker_ = std::thread([this] { WorkerLoop(); });
}

FakePool::~FakePool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
  if (dashboard_) dashboard_->Stop();
  if (server_) server_->Shutdown(std::chrono::milliseconds(0));
}

void FakePool::SetWorking(bool on) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    working_ = on;
  }
  cv_.notify_all();
}

void FakePool::SetHolding(bool on) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    holding_ = on;
  }
  cv_.notify_all();
}

void FakePool::WorkerLoop() {
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [this] { return stop_ || working_; });
      if (stop_) return;
    }
    auto grants = server_->queue()->Acquire("fake-1", 1, 100);
    if (!grants.ok()) return;
    for (const server::LeaseGrant& g : *grants) {
      bool hold;
      {
        std::lock_guard<std::mutex> lock(mu_);
        hold = holding_;
      }
      if (hold) {
        v1::JobProgress progress;
        progress.set_fraction(0.5);
        progress.set_steps_per_s(1000);
        auto hb = server_->queue()->Heartbeat("fake-1", g.job.lease_id, progress);
        if (!hb.ok()) ADD_FAILURE() << hb.status();
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait(lock, [this] { return stop_ || !holding_; });
      }
      v1::SimulationSpec spec;
      spec.ParseFromString(g.spec_blob);
      const double e = spec.scene().materials(0).youngs_modulus_pa();
      auto result = std::make_shared<v1::SimulationResult>();
      // x = 0, 0.5e-5, ..., 5e-5 m: F = E x exactly at the experiment's points.
      for (int k = 0; k <= 10; ++k) {
        v1::CurvePoint* p = result->add_curve();
        p->set_time_s(k * 1e-4);
        p->set_displacement_m(k * 0.5e-5);
        p->set_piston_force_n(e * k * 0.5e-5);
      }
      // Bonds: 10 intact, one more removed every 1e-5 m (samples at 0, 1e-5, 2e-5 m).
      for (int k = 0; k < 3; ++k) {
        v1::BondStatsSample* b = result->add_bond_stats();
        b->set_displacement_m(k * 1e-5);
        b->set_intact(10 - k);
        b->set_removed(k);
        b->set_quasi_broken_tension(k == 2 ? 1 : 0);
      }
      result->mutable_facts()->set_wall_time_s(kJobWallS);
      result->mutable_facts()->set_backend("cpu");
      auto done = server_->queue()->Complete("fake-1", g.job.lease_id, result);
      if (!done.ok()) ADD_FAILURE() << done.status();
    }
  }
}

}  // namespace bpmcal::dashboard_test
