// Time source of the job queue, injected so tests can drive lease expiry by hand.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>

namespace bpmcal::server {

class Clock {
 public:
  virtual ~Clock() = default;
  // Wall-clock time in Unix milliseconds (leases are stored as absolute times so that they
  // survive a coordinator restart). Thread-safe.
  virtual int64_t NowMs() const = 0;
};

class SystemClock final : public Clock {
 public:
  int64_t NowMs() const override {
    return std::chrono::duration_cast<std::chrono::milliseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  }
};

// A clock that moves only when told to. Thread-safe.
class FakeClock final : public Clock {
 public:
  explicit FakeClock(int64_t start_ms) : now_ms_(start_ms) {}
  int64_t NowMs() const override { return now_ms_.load(); }
  void AdvanceMs(int64_t ms) { now_ms_ += ms; }

 private:
  std::atomic<int64_t> now_ms_;
};

}  // namespace bpmcal::server
