// Load generator (not a ctest test): N worker threads run acquire -> complete cycles against a
// running bpmcal-coordinator with trivial jobs; prints cycles/s and AcquireJob latency
// percentiles. The issue-3 benchmark proper lives in bench/ (worker engineer); this is the
// coordinator's own check. Usage: cycle_load PORT WORKERS JOBS
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "bpmcal/v1/service.grpc.pb.h"
#include "grpcpp/create_channel.h"

namespace v1 = bpmcal::v1;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: cycle_load PORT WORKERS JOBS\n");
    return 2;
  }
  const std::string target = std::string("127.0.0.1:") + argv[1];
  const int workers = std::atoi(argv[2]);
  const int jobs = std::atoi(argv[3]);
  auto client = v1::CalibrationService::NewStub(
      grpc::CreateChannel(target, grpc::InsecureChannelCredentials()));
  v1::SubmitSimulationRequest sub;
  auto* spec = sub.mutable_spec();
  auto* m = spec->mutable_scene()->add_materials();
  m->set_youngs_modulus_pa(1e9);
  m->set_density_kg_m3(1000);
  spec->mutable_scene()->mutable_particle_contact()->set_restitution(0.5);
  spec->mutable_scene()->add_particles()->set_radius_m(1e-3);
  spec->mutable_scenario()->set_time_step_s(1e-7);
  spec->mutable_scenario()->mutable_dynamic()->set_end_time_s(1e-6);
  for (int i = 0; i < jobs; ++i) {
    grpc::ClientContext ctx;
    v1::SubmitSimulationResponse r;
    if (!client->SubmitSimulation(&ctx, sub, &r).ok()) return 1;
  }
  std::atomic<int> done{0};
  std::vector<std::vector<double>> lat(workers);
  std::vector<std::thread> threads;
  const auto start = Clock::now();
  for (int w = 0; w < workers; ++w) {
    threads.emplace_back([&, w] {
      // One channel per worker, as separate worker processes would have.
      grpc::ChannelArguments args;
      args.SetInt("grpc.channel_id", w);  // distinct channels (no subchannel sharing)
      auto stub = v1::WorkerService::NewStub(
          grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), args));
      v1::RegisterWorkerRequest reg;
      reg.set_worker_id("load-" + std::to_string(w));
      reg.mutable_capabilities()->set_backend(v1::BACKEND_CPU);
      v1::RegisterWorkerResponse reg_resp;
      {
        grpc::ClientContext ctx;
        if (!stub->RegisterWorker(&ctx, reg, &reg_resp).ok()) return;
      }
      while (done.load() < jobs) {
        v1::AcquireJobRequest acq;
        acq.set_worker_id(reg_resp.worker_id());
        acq.set_max_jobs(1);
        acq.set_wait_ms(200);
        v1::AcquireJobResponse leases;
        const auto t0 = Clock::now();
        grpc::ClientContext ctx;
        if (!stub->AcquireJob(&ctx, acq, &leases).ok()) return;
        if (leases.leases_size() == 0) continue;
        lat[w].push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        v1::CompleteJobRequest c;
        c.set_worker_id(reg_resp.worker_id());
        c.set_lease_id(leases.leases(0).lease_id());
        c.mutable_result()->mutable_facts()->set_steps(1);
        v1::CompleteJobResponse cr;
        grpc::ClientContext cctx;
        if (stub->CompleteJob(&cctx, c, &cr).ok() && cr.recorded()) ++done;
      }
    });
  }
  for (auto& t : threads) t.join();
  const double secs = std::chrono::duration<double>(Clock::now() - start).count();
  std::vector<double> all;
  for (auto& v : lat) all.insert(all.end(), v.begin(), v.end());
  std::sort(all.begin(), all.end());
  auto pct = [&](double p) { return all.empty() ? 0.0 : all[size_t(p * (all.size() - 1))]; };
  std::printf(
      "workers=%d cycles=%d seconds=%.3f cycles_per_s=%.0f acquire_p50_ms=%.3f "
      "acquire_p99_ms=%.3f\n",
      workers, done.load(), secs, done.load() / secs, pct(0.5), pct(0.99));
  return 0;
}
