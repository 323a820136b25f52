// CoordinatorServer: wires store, queue and the two gRPC services into a running server,
// with health checking, reflection, message-size limits and the lease-expiry ticker.
// Used by bpmcal-coordinator's main() and by in-process tests.
#pragma once

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "absl/status/statusor.h"
#include "grpcpp/server.h"
#include "server/campaign/engine.h"
#include "server/queue/job_queue.h"
#include "server/service/auth.h"
#include "server/service/inflight.h"
#include "server/store/job_artifact_store.h"
#include "server/store/sqlite_store.h"

namespace bpmcal::server {

struct ServerOptions {
  std::string listen = "127.0.0.1:0";
  QueueOptions queue;
  std::string client_token;  // "" = role open
  std::string worker_token;
  std::string tls_cert_pem;  // both set: TLS; else plaintext
  std::string tls_key_pem;
  // Larger requests get RESOURCE_EXHAUSTED from gRPC itself, before any handler runs.
  int max_message_bytes = 64 << 20;
  const Clock* clock = nullptr;  // null = system clock
};

class CoordinatorServer {
 public:
  // Takes ownership of `store`; starts serving. UNAVAILABLE if the address cannot be bound.
  static absl::StatusOr<std::unique_ptr<CoordinatorServer>> Start(
      std::unique_ptr<SqliteStore> store, ServerOptions options);
  ~CoordinatorServer();  // Shutdown(5 s) if not done

  int port() const { return port_; }
  JobQueue* queue() { return queue_.get(); }
  campaign::CampaignEngine* campaigns() { return campaigns_.get(); }
  SqliteStore* store() { return store_.get(); }

  // Graceful: health NOT_SERVING, refuse new RPCs (UNAVAILABLE), wake long polls, let the
  // RPCs inside handlers finish until `grace` passes, then stop gRPC (cancelling what is
  // left and closing connections), stop the ticker, drain and close the database.
  // Idempotent; thread-safe.
  void Shutdown(std::chrono::milliseconds grace);

 private:
  CoordinatorServer() = default;
  void TickerLoop();

  const Clock* clock_ = nullptr;
  std::unique_ptr<Clock> owned_clock_;
  std::unique_ptr<SqliteStore> store_;
  std::unique_ptr<JobQueue> queue_;
  std::unique_ptr<campaign::CampaignEngine> campaigns_;
  std::unique_ptr<JobArtifactStore> job_artifacts_;  // over store_ (destroyed before it)
  std::unique_ptr<TokenAuth> auth_;
  InflightRpcs inflight_;
  std::unique_ptr<grpc::Service> calibration_;
  std::unique_ptr<grpc::Service> worker_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;

  std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;  // guarded by mu_
  bool stopped_ = false;   // guarded by mu_
  int64_t tick_ms_ = 100;
  std::thread ticker_;
};

}  // namespace bpmcal::server
