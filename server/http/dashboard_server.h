// DashboardServer: the coordinator's web dashboard on its own HTTP port (--http-listen;
// docs/dashboard.md). Serves the embedded pages (assets.h), the JSON endpoints
// (campaign_json.h, pool_json.h), Server-Sent Event streams of the same JSON, and the
// pause/resume/cancel actions, each authorised here (http_auth.h) whatever the page shows.
//
// HTTP/1.1 by cpp-httplib (Debian's libcpp-httplib-dev) on a pool of kThreads threads; an open
// event stream holds one of them, so at most about kThreads pages (and their requests) are
// served at once. Thread safety: Start/Stop from one thread; the handlers run on the pool and
// only read the engine, queue and store (thread-safe) except for the actions, which call the
// engine's thread-safe Pause/Resume/Cancel.
#pragma once

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "absl/status/statusor.h"
#include "server/campaign/engine.h"
#include "server/http/http_auth.h"
#include "server/queue/job_queue.h"
#include "server/store/read_store.h"

namespace httplib {
class Server;
}

namespace bpmcal::server::http {

struct DashboardOptions {
  std::string listen;  // "host:port", "[v6]:port" or ":port" (all interfaces); port 0 = any
  HttpTokens tokens;
  // How often the pool, campaigns-list and job streams look for a change (campaign streams
  // wake on the engine's change notification instead).
  std::chrono::milliseconds poll{1000};
};

class DashboardServer {
 public:
  static constexpr int kThreads = 16;

  // Binds and starts serving. `engine`, `queue` and `store` must outlive the server.
  // INVALID_ARGUMENT for a malformed address, UNAVAILABLE if it cannot be bound.
  static absl::StatusOr<std::unique_ptr<DashboardServer>> Start(DashboardOptions options,
                                                                campaign::CampaignEngine* engine,
                                                                JobQueue* queue, ReadStore* store);
  ~DashboardServer();  // Stop()

  int port() const { return port_; }

  // Ends the event streams, stops accepting, waits for the handlers. Idempotent.
  void Stop();

 private:
  DashboardServer() = default;
  void Routes();
  bool Stopping();
  // Waits up to `d` or until Stop(); false once stopping.
  bool WaitFor(std::chrono::milliseconds d);

  DashboardOptions options_;
  campaign::CampaignEngine* engine_ = nullptr;
  JobQueue* queue_ = nullptr;
  ReadStore* store_ = nullptr;
  std::unique_ptr<httplib::Server> server_;
  int port_ = 0;
  std::thread thread_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;  // guarded by mu_
};

}  // namespace bpmcal::server::http
