// bpmcal-worker: see worker/flags.cc (--help) and docs/service.md.
#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "common/base/logging.h"
#include "common/base/version.h"
#include "common/metrics/http_server.h"
#include "common/net/connection.h"
#include "spdlog/spdlog.h"
#include "worker/flags.h"
#include "worker/metrics.h"
#include "worker/worker.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitOther = 1;
constexpr int kExitUsage = 2;
constexpr int kExitAuth = 7;

int Main(int argc, char** argv) {
  // Block SIGTERM/SIGINT in every thread (gRPC and OpenMP threads inherit the mask) and take
  // them with sigwait on one thread, where a normal function may be called.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  std::vector<std::string> args(argv + 1, argv + argc);
  auto flags = bpmcal::worker::ParseWorkerFlags(args, [](const char* n) { return std::getenv(n); });
  if (!flags.ok()) {
    std::fprintf(stderr, "bpmcal-worker: %s (see --help)\n",
                 std::string(flags.status().message()).c_str());
    return kExitUsage;
  }
  if (flags->help) {
    std::fputs(bpmcal::worker::WorkerUsage().c_str(), stdout);
    return kExitOk;
  }
  if (flags->version) {
    std::printf("bpmcal-worker %s\n", bpmcal::CodeVersion());
    return kExitOk;
  }
  bpmcal::SetUpLogging("bpmcal-worker", flags->log_level);

  std::unique_ptr<bpmcal::worker::JobRunner> backend_runner;
  if (flags->backend == "cuda") {
#if defined(BPMCAL_WITH_CUDA)
    auto cuda_runner = bpmcal::worker::MakeCudaJobRunner(flags->device);
    if (!cuda_runner.ok()) {
      spdlog::error("event=bad_backend backend=cuda device={} error=\"{}\"", flags->device,
                    cuda_runner.status().ToString());
      return kExitUsage;
    }
    backend_runner = *std::move(cuda_runner);
#else
    spdlog::error(
        "event=bad_backend backend=cuda reason=\"this worker was built without the CUDA "
        "backend\"");
    return kExitUsage;
#endif
  } else if (flags->backend != "cpu") {
    spdlog::error("event=bad_backend backend={} reason=\"unknown backend\"", flags->backend);
    return kExitUsage;
  } else {
    backend_runner = bpmcal::worker::MakeCpuJobRunner(flags->threads);
  }
  bpmcal::net::ConnectionOptions connection;
  connection.server = flags->server;
  connection.token = flags->config.token;
  connection.tls_ca_file = flags->tls_ca_file;
  auto channel = bpmcal::net::MakeChannel(connection);
  if (!channel.ok()) {
    spdlog::error("event=bad_connection error=\"{}\"", channel.status().ToString());
    return kExitUsage;
  }
  bpmcal::worker::RunStats run_stats;
  auto runner = bpmcal::worker::MakeMeteredJobRunner(std::move(backend_runner), &run_stats);
  const bpmcal::v1::Capabilities caps = runner->Capabilities();
  bpmcal::worker::Worker worker(flags->config, bpmcal::v1::WorkerService::NewStub(*channel),
                                std::move(runner));
  std::unique_ptr<bpmcal::metrics::HttpServer> metrics;
  if (!flags->metrics_listen.empty()) {
    auto started =
        bpmcal::metrics::HttpServer::Start(flags->metrics_listen, [&run_stats, &worker, caps] {
          return bpmcal::worker::RenderWorkerMetrics(run_stats, worker.counters(), caps);
        });
    if (!started.ok()) {
      spdlog::error("event=bad_metrics_listen error=\"{}\"", started.status().ToString());
      return kExitUsage;
    }
    metrics = std::move(*started);
    spdlog::info("event=metrics_listening address={} port={}", flags->metrics_listen,
                 metrics->port());
  }
  std::thread([&worker, signals] {
    int signal_number = 0;
    while (sigwait(&signals, &signal_number) == 0) {
      spdlog::info("event=signal signal={}", signal_number);
      worker.RequestShutdown();
    }
  }).detach();
  spdlog::info(
      "event=starting worker={} server={} tls={} batch={} max_threads={}", flags->config.worker_id,
      flags->server, !flags->tls_ca_file.empty(),
      flags->config.max_batch > 0 ? flags->config.max_batch : std::max(caps.max_batch(), 1u),
      flags->threads);
  const absl::Status status = worker.Run();
  if (!status.ok()) {
    spdlog::error("event=exit worker={} error=\"{}\"", flags->config.worker_id, status.ToString());
    const bool auth = status.code() == absl::StatusCode::kUnauthenticated ||
                      status.code() == absl::StatusCode::kPermissionDenied;
    if (auth) return kExitAuth;
    return status.code() == absl::StatusCode::kInvalidArgument ? kExitUsage : kExitOther;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bpmcal-worker: fatal: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "bpmcal-worker: fatal: unknown exception\n");
  }
  return kExitOther;
}
