// Counts RPCs inside handlers so shutdown can wait for exactly those (gRPC's own
// Server::Shutdown(deadline) also waits for idle client connections to go away, which can
// take seconds). Thread-safe.
#pragma once

#include <atomic>
#include <chrono>
#include <thread>

namespace bpmcal::server {

class InflightRpcs {
 public:
  // RAII: counts one handler invocation; `admitted()` is false once Close() was called (the
  // handler must then answer UNAVAILABLE).
  class Scope {
   public:
    explicit Scope(InflightRpcs* r) : r_(r) {
      r_->count_.fetch_add(1);
      admitted_ = !r_->closed_.load();
    }
    ~Scope() { r_->count_.fetch_sub(1); }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;
    bool admitted() const { return admitted_; }

   private:
    InflightRpcs* r_;
    bool admitted_;
  };

  void Close() { closed_.store(true); }

  // After Close(): waits until no handler runs or `grace` passed; true if drained.
  bool WaitDrained(std::chrono::milliseconds grace) const {
    const auto end = std::chrono::steady_clock::now() + grace;
    while (count_.load() > 0) {
      if (std::chrono::steady_clock::now() >= end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }

 private:
  std::atomic<int> count_{0};
  std::atomic<bool> closed_{false};
};

}  // namespace bpmcal::server
