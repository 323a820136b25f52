#include "worker/backoff.h"

#include <algorithm>
#include <cmath>

namespace bpmcal::worker {

Backoff::Backoff(std::chrono::milliseconds initial, std::chrono::milliseconds max,
                 double jitter_fraction, uint64_t seed)
    : initial_(initial),
      max_(std::max(max, initial)),
      current_(initial),
      jitter_fraction_(std::clamp(jitter_fraction, 0.0, 1.0)),
      state_(seed) {}

double Backoff::NextUnit() {
  // splitmix64 (Steele, Lea, Flood 2014); the top 53 bits give a double in [0, 1).
  uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

std::chrono::milliseconds Backoff::Next() {
  const double base = static_cast<double>(current_.count());
  const double factor = 1.0 + jitter_fraction_ * (2.0 * NextUnit() - 1.0);
  const auto delay = std::chrono::milliseconds(static_cast<int64_t>(std::llround(base * factor)));
  current_ = std::min(max_, current_ * 2);
  return delay;
}

}  // namespace bpmcal::worker
