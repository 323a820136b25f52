// Bounded exponential backoff for reconnects and result uploads.
#pragma once

#include <chrono>
#include <cstdint>

namespace bpmcal::worker {

// Delay sequence: initial, initial*2, ... capped at max, each with +-jitter_fraction
// multiplicative jitter (so a fleet of workers does not reconnect in lock-step after a
// coordinator restart). The jitter comes from a splitmix64 stream seeded by `seed`, so a given
// seed gives the same sequence. Not thread-safe (one per retry loop).
class Backoff {
 public:
  Backoff(std::chrono::milliseconds initial, std::chrono::milliseconds max,
          double jitter_fraction = 0.2, uint64_t seed = 1);

  // The next delay to wait; advances the sequence.
  std::chrono::milliseconds Next();
  // Back to the initial delay (after a success).
  void Reset() { current_ = initial_; }

 private:
  double NextUnit();  // uniform in [0, 1)

  std::chrono::milliseconds initial_;
  std::chrono::milliseconds max_;
  std::chrono::milliseconds current_;
  double jitter_fraction_;
  uint64_t state_;
};

}  // namespace bpmcal::worker
