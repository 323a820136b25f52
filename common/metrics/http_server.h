// A minimal HTTP/1.0 responder for Prometheus scrapes: one thread accepts connections on a
// TCP address and answers `GET /metrics` (query string ignored) with the text `render()`
// returns, as text/plain; version=0.0.4. Any other path is 404, any other method 405, a
// request line not received within 5 s or longer than 8 KiB is dropped. One request per
// connection (Connection: close), served one at a time: a scrape is small and rare, and a
// slow client delays only other scrapes, never the service.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "absl/status/statusor.h"

namespace bpmcal::metrics {

// Splits "host:port", "[v6]:port" or ":port" (host "" = all interfaces). INVALID_ARGUMENT for
// a missing port, a malformed bracket or a port outside [0, 65535]. Pure; thread-safe. Shared
// by this server and the coordinator's dashboard (server/http).
absl::Status SplitHostPort(const std::string& listen, std::string* host, std::string* port);

class HttpServer {
 public:
  // Binds `listen` ("host:port", "[v6]:port", ":port" = all interfaces; port 0 = pick one)
  // and starts serving. `render` is called on the server's thread for every scrape and must
  // be thread-safe with respect to the rest of the program. INVALID_ARGUMENT for a malformed
  // address, UNAVAILABLE if it cannot be bound.
  static absl::StatusOr<std::unique_ptr<HttpServer>> Start(const std::string& listen,
                                                           std::function<std::string()> render);
  ~HttpServer();  // stops the thread and closes the socket

  int port() const { return port_; }

 private:
  HttpServer() = default;
  void Loop();
  void Serve(int fd);

  std::function<std::string()> render_;
  int listen_fd_ = -1;
  int wake_fd_[2] = {-1, -1};  // a pipe: a byte written wakes the poll() to stop
  int port_ = 0;
  std::thread thread_;
};

}  // namespace bpmcal::metrics
