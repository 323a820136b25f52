#include "server/service/coordinator_server.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "common/net/default_address.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/health_check_service_interface.h"
#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server_builder.h"
#include "server/service/calibration_service.h"
#include "server/service/local_socket.h"
#include "server/service/worker_service.h"
#include "spdlog/spdlog.h"

namespace bpmcal::server {

absl::StatusOr<std::unique_ptr<CoordinatorServer>> CoordinatorServer::Start(
    std::unique_ptr<SqliteStore> store, ServerOptions options) {
  std::unique_ptr<CoordinatorServer> s(new CoordinatorServer());
  if (options.clock == nullptr) {
    s->owned_clock_ = std::make_unique<SystemClock>();
    options.clock = s->owned_clock_.get();
  }
  s->clock_ = options.clock;
  s->store_ = std::move(store);
  absl::StatusOr<std::unique_ptr<JobQueue>> queue =
      JobQueue::Create(s->store_.get(), s->clock_, options.queue);
  if (!queue.ok()) return queue.status();
  s->queue_ = std::move(*queue);
  s->auth_ = std::make_unique<TokenAuth>(options.client_token, options.worker_token);
  s->campaigns_ =
      std::make_unique<campaign::CampaignEngine>(s->queue_.get(), s->store_.get(), s->clock_);
  s->job_artifacts_ = std::make_unique<JobArtifactStore>(s->store_.get());
  s->calibration_ = std::make_unique<CalibrationServiceImpl>(
      s->queue_.get(), s->store_.get(), s->store_.get(), s->auth_.get(), s->clock_, &s->inflight_,
      s->campaigns_.get(), s->job_artifacts_.get());
  s->worker_ =
      std::make_unique<WorkerServiceImpl>(s->queue_.get(), s->store_.get(), s->auth_.get(),
                                          &s->inflight_, s->job_artifacts_.get(), s->clock_);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  std::shared_ptr<grpc::ServerCredentials> creds;
  if (!options.tls_cert_pem.empty()) {
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back({options.tls_key_pem, options.tls_cert_pem});
    creds = grpc::SslServerCredentials(ssl);
  } else {
    creds = grpc::InsecureServerCredentials();
  }
  std::string socket_path;
  const bool unix_socket = net::IsUnixAddress(options.listen, &socket_path);
  if (unix_socket) {
    if (absl::Status st = PrepareSocketDirectory(socket_path); !st.ok()) return st;
  }
  builder.AddListeningPort(options.listen, creds, &s->port_);
  builder.RegisterService(s->calibration_.get());
  builder.RegisterService(s->worker_.get());
  builder.SetMaxReceiveMessageSize(options.max_message_bytes);
  builder.SetMaxSendMessageSize(options.max_message_bytes);
  s->server_ = builder.BuildAndStart();
  if (!s->server_ || s->port_ == 0) {
    return absl::UnavailableError(
        absl::StrCat("cannot listen on ", options.listen, " (address in use or invalid?)"));
  }
  if (unix_socket) {
    if (absl::Status st = RestrictSocket(socket_path); !st.ok()) return st;
  }
  if (!unix_socket && options.client_token.empty() && options.worker_token.empty()) {
    spdlog::warn(
        "listening on {} without tokens: every user of this host can submit, cancel and "
        "complete jobs; use the default unix socket or set tokens on a shared host",
        options.listen);
  }
  // Unfinished campaigns continue by replay (server/campaign/engine.h).
  if (absl::Status resumed = s->campaigns_->ResumeAll(); !resumed.ok()) return resumed;
  // Expire leases promptly: within ~5% of a lease period, at most every 100 ms.
  s->tick_ms_ = std::clamp<int64_t>(options.queue.lease_ms / 20, 5, 100);
  s->ticker_ = std::thread([p = s.get()] { p->TickerLoop(); });
  spdlog::info("event=serving listen={} port={} lease_ms={} schema={} tls={} auth={}",
               options.listen, s->port_, options.queue.lease_ms, s->store_->schema_version(),
               options.tls_cert_pem.empty() ? "off" : "on",
               options.client_token.empty() && options.worker_token.empty() ? "off" : "on");
  return s;
}

CoordinatorServer::~CoordinatorServer() { Shutdown(std::chrono::seconds(5)); }

void CoordinatorServer::TickerLoop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!stopping_) {
    cv_.wait_for(lock, std::chrono::milliseconds(tick_ms_));
    if (stopping_) break;
    lock.unlock();
    queue_->ExpireLeases();
    lock.lock();
  }
}

void CoordinatorServer::Shutdown(std::chrono::milliseconds grace) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopped_) return;
    stopped_ = true;
  }
  spdlog::info("event=shutting_down grace_ms={}", grace.count());
  if (server_) {
    if (auto* health = server_->GetHealthCheckService()) health->SetServingStatus(false);
    inflight_.Close();
    queue_->Shutdown();  // long polls answer now (empty), so they do not hold the shutdown
    // Optimizer threads stop (campaigns stay as stored, a restart replays them) and
    // WatchCampaign streams end, so neither holds the drain.
    campaigns_->Shutdown();
    if (!inflight_.WaitDrained(grace))
      spdlog::warn("event=shutdown_grace_exceeded reason=\"in-flight RPCs still running\"");
    // Handlers are done (or out of time): stop at once, so idle client connections cannot
    // hold the shutdown (gRPC would wait for them up to the deadline).
    server_->Shutdown(std::chrono::system_clock::now());
    server_->Wait();
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (ticker_.joinable()) ticker_.join();
  if (campaigns_) campaigns_->Shutdown();  // (when the server never started)
  server_.reset();
  queue_.reset();
  store_.reset();  // drains queued writes, checkpoints, closes
  spdlog::info("event=stopped database=closed");
}

}  // namespace bpmcal::server
