// bpmcal_bench_service: job cycles per second (AcquireJob -> CompleteJob with a trivial job)
// with 1, 8 and 32 concurrent worker clients, each a thread with its own channel (its own TCP
// connection), against a real bpmcal-coordinator on loopback with durable commits, plus the
// dispatch latency (AcquireJob call time when a job is waiting) p50/p99.
//
// Each level gets a fresh coordinator and database, pre-filled with --jobs jobs before the
// clock starts, so every AcquireJob finds work; the measured phase ends when the queue is
// empty. Usage: bpmcal_bench_service [--coordinator PATH] [--jobs N] [--workers 1,8,32]
// [--dir DIR] (DIR holds the databases; default /tmp, which must not be a tmpfs for the
// numbers to include real fsyncs).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "bpmcal/v1/service.grpc.pb.h"
#include "common/net/connection.h"

extern char** environ;

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

struct Options {
  std::string coordinator = BPMCAL_COORDINATOR_BIN;
  int jobs = 4000;
  std::vector<int> workers = {1, 8, 32};
  std::string dir = "/tmp";  // where each level's database lives (must be a real disk: fsync)
};

struct LevelResult {
  int workers = 0;
  int64_t cycles = 0;
  double seconds = 0;
  double acquire_p50_ms = 0, acquire_p99_ms = 0, complete_p50_ms = 0, complete_p99_ms = 0;
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t k = static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(k, v.size() - 1)];
}

// The smallest valid spec (two spheres, 10 steps); the benchmark never runs it.
bpmcal::v1::SimulationSpec TrivialSpec() {
  bpmcal::v1::SimulationSpec spec;
  auto* m = spec.mutable_scene()->add_materials();
  m->set_youngs_modulus_pa(1e7);
  m->set_poisson_ratio(0.2);
  m->set_density_kg_m3(1000);
  spec.mutable_scene()->mutable_particle_contact()->set_restitution(0.5);
  for (int k = 0; k < 2; ++k) {
    auto* p = spec.mutable_scene()->add_particles();
    p->set_radius_m(1e-3);
    p->mutable_position_m()->set_x(k == 0 ? -2e-3 : 2e-3);
  }
  spec.mutable_scenario()->set_name("bench");
  spec.mutable_scenario()->set_time_step_s(1e-6);
  spec.mutable_scenario()->mutable_dynamic()->set_end_time_s(1e-5);
  return spec;
}

std::shared_ptr<grpc::Channel> Channel(const std::string& address) {
  bpmcal::net::ConnectionOptions o;
  o.server = address;
  return *bpmcal::net::MakeChannel(o);
}

class CoordinatorProcess {
 public:
  CoordinatorProcess(const std::string& binary, const std::string& dir) {
    port_file_ = dir + "/port";
    std::vector<std::string> args = {binary,
                                     "--db",
                                     dir + "/bench.db",
                                     "--listen",
                                     "127.0.0.1:0",
                                     "--port-file",
                                     port_file_,
                                     "--lease-seconds",
                                     "60",
                                     "--max-wait-ms",
                                     "1000",
                                     "--log-level",
                                     "warn"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    const std::string log = dir + "/coordinator.log";
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
    if (posix_spawn(&pid_, binary.c_str(), &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~CoordinatorProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
  }
  // host:port once serving, "" after 15 s.
  std::string WaitAddress() {
    for (int i = 0; i < 1500 && pid_ > 0; ++i) {
      std::ifstream in(port_file_);
      std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      int port = 0;
      if (!text.empty() && text.back() == '\n' &&
          absl::SimpleAtoi(text.substr(0, text.size() - 1), &port)) {
        return absl::StrCat("127.0.0.1:", port);
      }
      std::this_thread::sleep_for(milliseconds(10));
    }
    return "";
  }

 private:
  pid_t pid_ = -1;
  std::string port_file_;
};

bool Fill(const std::string& address, int jobs) {
  const bpmcal::v1::SimulationSpec spec = TrivialSpec();
  std::atomic<int> next{0};
  std::atomic<bool> ok{true};
  std::vector<std::thread> threads;
  for (int t = 0; t < 16; ++t) {
    threads.emplace_back([&] {
      auto stub = bpmcal::v1::CalibrationService::NewStub(Channel(address));
      for (int i = next++; i < jobs && ok; i = next++) {
        bpmcal::v1::SubmitSimulationRequest req;
        *req.mutable_spec() = spec;
        req.set_name(absl::StrCat("bench-", i));
        bpmcal::v1::SubmitSimulationResponse resp;
        grpc::ClientContext ctx;
        bpmcal::net::PrepareContext(&ctx, "", milliseconds(30000));
        const grpc::Status s = stub->SubmitSimulation(&ctx, req, &resp);
        if (!s.ok()) {
          std::fprintf(stderr, "submit: %s\n", s.error_message().c_str());
          ok = false;
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  return ok;
}

LevelResult RunLevel(const Options& opt, int workers) {
  LevelResult r;
  r.workers = workers;
  std::string tmpl = opt.dir + "/bpmcal-bench-XXXXXX";
  if (mkdtemp(tmpl.data()) == nullptr) {
    std::fprintf(stderr, "cannot create a folder in %s\n", opt.dir.c_str());
    return r;
  }
  const std::string dir = tmpl;
  {
    CoordinatorProcess coordinator(opt.coordinator, dir);
    const std::string address = coordinator.WaitAddress();
    if (address.empty() || !Fill(address, opt.jobs)) {
      std::fprintf(stderr, "coordinator did not start or refused jobs; see %s\n", dir.c_str());
      return r;
    }
    std::vector<std::vector<double>> acquire_ms(workers), complete_ms(workers);
    std::atomic<int64_t> cycles{0};
    std::atomic<int> ready{0};
    std::atomic<bool> go{false};
    std::vector<std::thread> threads;
    for (int w = 0; w < workers; ++w) {
      threads.emplace_back([&, w] {
        auto stub = bpmcal::v1::WorkerService::NewStub(Channel(address));
        const std::string id = absl::StrCat("bench-worker-", w);
        bpmcal::v1::RegisterWorkerRequest reg;
        reg.set_worker_id(id);
        reg.mutable_capabilities()->set_backend(bpmcal::v1::BACKEND_CPU);
        reg.mutable_capabilities()->set_max_batch(1);
        bpmcal::v1::RegisterWorkerResponse reg_resp;
        grpc::ClientContext reg_ctx;
        bpmcal::net::PrepareContext(&reg_ctx, "", milliseconds(10000));
        stub->RegisterWorker(&reg_ctx, reg, &reg_resp);
        ++ready;
        while (!go) std::this_thread::yield();
        for (;;) {
          bpmcal::v1::AcquireJobRequest areq;
          areq.set_worker_id(id);
          areq.set_max_jobs(1);
          areq.set_wait_ms(0);  // the queue is pre-filled; empty means done
          bpmcal::v1::AcquireJobResponse aresp;
          grpc::ClientContext actx;
          bpmcal::net::PrepareContext(&actx, "", milliseconds(10000));
          const auto t0 = Clock::now();
          const grpc::Status as = stub->AcquireJob(&actx, areq, &aresp);
          const auto t1 = Clock::now();
          if (!as.ok() || aresp.leases_size() == 0) break;
          acquire_ms[w].push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
          bpmcal::v1::CompleteJobRequest creq;
          creq.set_worker_id(id);
          creq.set_lease_id(aresp.leases(0).lease_id());
          creq.mutable_result()->mutable_facts()->set_steps(10);
          bpmcal::v1::CompleteJobResponse cresp;
          grpc::ClientContext cctx;
          bpmcal::net::PrepareContext(&cctx, "", milliseconds(10000));
          const grpc::Status cs = stub->CompleteJob(&cctx, creq, &cresp);
          const auto t2 = Clock::now();
          if (!cs.ok()) {
            std::fprintf(stderr, "complete: %s\n", cs.error_message().c_str());
            break;
          }
          complete_ms[w].push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
          ++cycles;
        }
      });
    }
    while (ready < workers) std::this_thread::sleep_for(milliseconds(1));
    const auto start = Clock::now();
    go = true;
    for (auto& t : threads) t.join();
    r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    r.cycles = cycles;
    std::vector<double> all_a, all_c;
    for (int w = 0; w < workers; ++w) {
      all_a.insert(all_a.end(), acquire_ms[w].begin(), acquire_ms[w].end());
      all_c.insert(all_c.end(), complete_ms[w].begin(), complete_ms[w].end());
    }
    r.acquire_p50_ms = Percentile(all_a, 0.50);
    r.acquire_p99_ms = Percentile(all_a, 0.99);
    r.complete_p50_ms = Percentile(all_c, 0.50);
    r.complete_p99_ms = Percentile(all_c, 0.99);
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return r;
}

std::string Machine() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model = "unknown CPU";
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  }
  return absl::StrCat(model, ", ", std::thread::hardware_concurrency(), " logical CPUs");
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--coordinator" && has_value) {
      opt.coordinator = argv[++i];
    } else if (a == "--dir" && has_value) {
      opt.dir = argv[++i];
    } else if (a == "--jobs" && has_value && absl::SimpleAtoi(argv[i + 1], &opt.jobs) &&
               opt.jobs > 0) {
      ++i;
    } else if (a == "--workers" && has_value) {
      opt.workers.clear();
      for (auto part : absl::StrSplit(argv[++i], ',')) {
        int n = 0;
        if (!absl::SimpleAtoi(part, &n) || n <= 0) {
          std::fprintf(stderr, "--workers: expected e.g. 1,8,32\n");
          return 2;
        }
        opt.workers.push_back(n);
      }
    } else {
      std::fprintf(stderr,
                   "usage: %s [--coordinator PATH] [--jobs N] [--workers 1,8,32] [--dir DIR]\n",
                   argv[0]);
      return 2;
    }
  }
  std::printf("bpmcal job service benchmark: %d pre-queued jobs per level, durable commits\n",
              opt.jobs);
  std::printf("machine: %s; databases under %s\n\n", Machine().c_str(), opt.dir.c_str());
  std::printf(
      "| workers | cycles | seconds | cycles/s | acquire p50 ms | acquire p99 ms | complete p50 ms "
      "| complete p99 ms |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  int rc = 0;
  for (int w : opt.workers) {
    const LevelResult r = RunLevel(opt, w);
    if (r.cycles == 0) rc = 1;
    std::printf("| %d | %lld | %.2f | %.0f | %.2f | %.2f | %.2f | %.2f |\n", r.workers,
                static_cast<long long>(r.cycles), r.seconds,
                r.seconds > 0 ? static_cast<double>(r.cycles) / r.seconds : 0.0, r.acquire_p50_ms,
                r.acquire_p99_ms, r.complete_p50_ms, r.complete_p99_ms);
    std::fflush(stdout);
  }
  return rc;
}
