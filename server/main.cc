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
#include "server/flags.h"
#include "server/service/coordinator_server.h"
#include "spdlog/sinks/stdout_color_sinks.h"
#include "spdlog/spdlog.h"

namespace {

using bpmcal::server::CoordinatorFlags;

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
  // Everything this process creates (database, WAL, socket, port file) is its user's alone.
  umask(077);
  absl::StatusOr<CoordinatorFlags> flags = bpmcal::server::ParseCoordinatorFlags(argc, argv);
  if (!flags.ok()) {
    std::fprintf(stderr, "bpmcal-coordinator: %s\n", std::string(flags.status().message()).c_str());
    return 1;
  }
  if (flags->help) {
    std::fputs(bpmcal::server::kCoordinatorUsage, stdout);
    return 0;
  }
  // Debian's Abseil is built with mutex deadlock detection on; gRPC's absl::Mutex calls then
  // spend measurable time in GraphCycles bookkeeping (seen in perf on the dispatch path).
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
  // Logs go to stderr (journald/kubectl logs collect it); stdout stays free for --help.
  spdlog::set_default_logger(spdlog::stderr_color_mt("bpmcal-coordinator"));
  spdlog::set_level(flags->log_level == "debug"  ? spdlog::level::debug
                    : flags->log_level == "warn" ? spdlog::level::warn
                                                 : spdlog::level::info);
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");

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
      spdlog::critical("cannot read --tls-cert {} or --tls-key {}", flags->tls_cert,
                       flags->tls_key);
      return 1;
    }
  }

  using bpmcal::server::DbCheck;
  bpmcal::server::StoreOptions store_options;
  store_options.check = flags->db_check == "full"   ? DbCheck::kFull
                        : flags->db_check == "none" ? DbCheck::kNone
                                                    : DbCheck::kQuick;
  auto store = bpmcal::server::SqliteStore::Open(flags->db, store_options);
  if (!store.ok()) {
    spdlog::critical("{}", std::string(store.status().message()));
    return 2;
  }
  auto server = bpmcal::server::CoordinatorServer::Start(std::move(*store), options);
  if (!server.ok()) {
    spdlog::critical("{}", std::string(server.status().message()));
    return 1;
  }
  if (!flags->port_file.empty() && !WritePortFile(flags->port_file, (*server)->port())) {
    spdlog::critical("cannot write --port-file {}", flags->port_file);
    (*server)->Shutdown(std::chrono::seconds(0));
    return 1;
  }
  int sig = 0;
  sigwait(&stop_signals, &sig);
  spdlog::info("received signal {}", sig);
  (*server)->Shutdown(kShutdownGrace);
  return 0;
}
