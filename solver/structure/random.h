// Portable, seedable pseudo-random numbers for the structure generators.
//
// std::uniform_real_distribution and friends are implementation-defined, so the same seed
// would give different structures on different standard libraries. This file fixes every bit:
// SplitMix64 (Steele, Lea & Flood 2014) expands the 64-bit seed into the 256-bit state of
// xoshiro256** (Blackman & Vigna 2018), and doubles take the top 53 bits of one output.
#pragma once

#include <cstdint>

namespace bpmcal {

// One SplitMix64 step: advances `state` and returns the next output. Pure integer arithmetic.
inline std::uint64_t SplitMix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// xoshiro256**. Not thread-safe (one generator per thread); copyable to fork a stream.
class Xoshiro256 {
 public:
  explicit Xoshiro256(std::uint64_t seed) {
    std::uint64_t sm = seed;
    for (auto& word : s_) word = SplitMix64(sm);  // never all zero: SplitMix64 is a bijection
  }

  std::uint64_t Next() {
    const std::uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  // Uniform double in [0, 1): the top 53 bits times 2^-53 (exact, no rounding).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

  // Uniform double in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

 private:
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace bpmcal
