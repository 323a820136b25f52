// bpmcal-coordinator: see server/flags.cc for the command line and exit codes.
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/synchronization/mutex.h"
#include "common/base/logging.h"
#include "common/base/version.h"
#include "common/metrics/http_server.h"
#include "server/admin/admin.h"
#include "server/flags.h"
#include "server/http/dashboard_server.h"
#include "server/metrics/coordinator_metrics.h"
#include "server/service/coordinator_server.h"
#include "spdlog/spdlog.h"

namespace {

using bpmcal::server::CoordinatorFlags;
using bpmcal::server::kCoordinatorExitDatabase;
using bpmcal::server::kCoordinatorExitOk;
using bpmcal::server::kCoordinatorExitStartup;
using bpmcal::server::kCoordinatorExitUsage;

// Grace for in-flight RPCs at SIGTERM; below Kubernetes' and systemd's default 30 s/90 s stop
// timeouts, above a result upload of a large curve on loopback.
constexpr auto kShutdownGrace = std::chrono::seconds(10);

bool ReadFile(const std::string& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::stringstream ss;
  ss << in.rdbuf();
  *out = ss.str();
  return true;
}

// Written to a temporary name and renamed, so a reader never sees a partial number.
bool WritePortFile(const std::string& path, int port) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << port << "\n";
    if (!out.flush()) return false;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  return !ec;
}

}  // namespace

int main(int argc, char** argv) {
  // Everything this process creates (database, WAL, socket, port file, backups) is its user's
  // alone (issue 7 item 8).
  umask(077);
  if (argc > 1 && bpmcal::server::IsAdminCommand(argv[1])) {
    return bpmcal::server::RunAdminCommand(argc - 1, argv + 1);
  }
  absl::StatusOr<CoordinatorFlags> flags = bpmcal::server::ParseCoordinatorFlags(argc, argv);
  if (!flags.ok()) {
    std::fprintf(stderr, "bpmcal-coordinator: %s (see --help)\n",
                 std::string(flags.status().message()).c_str());
    return kCoordinatorExitUsage;
  }
  if (flags->help) {
    std::fputs(bpmcal::server::kCoordinatorUsage, stdout);
    return kCoordinatorExitOk;
  }
  if (flags->version) {
    std::printf("bpmcal-coordinator %s\n", bpmcal::CodeVersion());
    return kCoordinatorExitOk;
  }
  // Debian's Abseil is built with mutex deadlock detection on; gRPC's absl::Mutex calls then
  // spend measurable time in GraphCycles bookkeeping (seen in perf on the dispatch path).
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
  // Logs go to stderr (journald/kubectl logs collect it); stdout stays free for --help.
  bpmcal::SetUpLogging("bpmcal-coordinator", flags->log_level);

  // Block the stop signals before any thread starts, so every thread inherits the mask and
  // only the sigwait below receives them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  bpmcal::server::ServerOptions options;
  options.listen = flags->listen;
  options.queue.lease_ms = static_cast<int64_t>(flags->lease_seconds * 1000.0 + 0.5);
  options.queue.heartbeat_ms = flags->heartbeat_ms;
  options.queue.default_max_attempts = flags->max_attempts;
  options.queue.max_wait_ms = flags->max_wait_ms;
  options.client_token = flags->client_token;
  options.worker_token = flags->worker_token;
  if (!flags->tls_cert.empty()) {
    if (!ReadFile(flags->tls_cert, &options.tls_cert_pem) ||
        !ReadFile(flags->tls_key, &options.tls_key_pem)) {
      spdlog::critical("event=bad_tls reason=\"cannot read --tls-cert {} or --tls-key {}\"",
                       flags->tls_cert, flags->tls_key);
      return kCoordinatorExitStartup;
    }
  }

  using bpmcal::server::DbCheck;
  bpmcal::server::StoreOptions store_options;
  store_options.check = flags->db_check == "full"   ? DbCheck::kFull
                        : flags->db_check == "none" ? DbCheck::kNone
                                                    : DbCheck::kQuick;
  auto store = bpmcal::server::SqliteStore::Open(flags->db, store_options);
  if (!store.ok()) {
    spdlog::critical("event=database_refused db={} error=\"{}\"", flags->db,
                     std::string(store.status().message()));
    return kCoordinatorExitDatabase;
  }
  auto server = bpmcal::server::CoordinatorServer::Start(std::move(*store), options);
  if (!server.ok()) {
    spdlog::critical("event=start_failed error=\"{}\"", std::string(server.status().message()));
    return kCoordinatorExitStartup;
  }
  if (!flags->port_file.empty() && !WritePortFile(flags->port_file, (*server)->port())) {
    spdlog::critical("event=port_file_failed path={}", flags->port_file);
    (*server)->Shutdown(std::chrono::seconds(0));
    return kCoordinatorExitStartup;
  }
  std::unique_ptr<bpmcal::metrics::HttpServer> metrics;
  if (!flags->metrics_listen.empty()) {
    bpmcal::server::CoordinatorServer* s = server->get();
    auto started = bpmcal::metrics::HttpServer::Start(flags->metrics_listen, [s] {
      return bpmcal::server::RenderCoordinatorMetrics(*s->queue(), *s->store());
    });
    if (!started.ok()) {
      spdlog::critical("event=metrics_failed error=\"--metrics-listen: {}\"",
                       std::string(started.status().message()));
      (*server)->Shutdown(std::chrono::seconds(0));
      return kCoordinatorExitStartup;
    }
    metrics = std::move(*started);
    spdlog::info("event=metrics_serving url=http://{}/metrics port={}", flags->metrics_listen,
                 metrics->port());
  }
  std::unique_ptr<bpmcal::server::http::DashboardServer> dashboard;
  if (!flags->http_listen.empty()) {
    bpmcal::server::CoordinatorServer* s = server->get();
    auto started = bpmcal::server::http::DashboardServer::Start(
        {.listen = flags->http_listen,
         .tokens = {flags->client_token, flags->http_view_token, flags->worker_token}},
        s->campaigns(), s->queue(), s->store());
    if (!started.ok()) {
      spdlog::critical("event=dashboard_failed error=\"--http-listen: {}\"",
                       std::string(started.status().message()));
      (*server)->Shutdown(std::chrono::seconds(0));
      return kCoordinatorExitStartup;
    }
    dashboard = std::move(*started);
    spdlog::info("event=dashboard_serving listen={} port={}", flags->http_listen,
                 dashboard->port());
  }
  int sig = 0;
  sigwait(&stop_signals, &sig);
  spdlog::info("event=signal signal={}", sig);
  dashboard.reset();  // before the engine, queue and store it reads go away
  metrics.reset();
  (*server)->Shutdown(kShutdownGrace);
  return kCoordinatorExitOk;
}
