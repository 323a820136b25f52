#include "solver/structure/random.h"

#include <cstdint>

#include "gtest/gtest.h"

namespace bpmcal {
namespace {

TEST(SplitMix64, MatchesPublishedSequence) {
  // Outputs of the reference splitmix64.c (Vigna) seeded with 0, recomputed independently with
  // a 5-line Python transcription of the published algorithm. Exact.
  std::uint64_t state = 0;
  EXPECT_EQ(SplitMix64(state), 0xE220A8397B1DCDAFULL);
  EXPECT_EQ(SplitMix64(state), 0x6E789E6AA1B965F4ULL);
  EXPECT_EQ(SplitMix64(state), 0x06C45D188009454FULL);
}

TEST(Xoshiro256, UniformIsInUnitIntervalWithMeanOneHalf) {
  // 10^5 uniform samples: mean 1/2, variance 1/12; standard error of the mean
  // sqrt(1/12 / 1e5) = 9.1e-4, tolerance 5 sigma = 4.6e-3.
  Xoshiro256 rng(42);
  double sum = 0.0, sum2 = 0.0;
  constexpr int kSamples = 100000;
  for (int k = 0; k < kSamples; ++k) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  EXPECT_NEAR(sum / kSamples, 0.5, 4.6e-3);
  // Variance 1/12 = 0.08333; its standard error ~ sqrt(1/180 / 1e5) = 2.4e-4; 5 sigma.
  EXPECT_NEAR(sum2 / kSamples - (sum / kSamples) * (sum / kSamples), 1.0 / 12.0, 1.2e-3);
}

TEST(Xoshiro256, SameSeedSameStreamDifferentSeedDifferentStream) {
  Xoshiro256 a(7), b(7), c(8);
  int differ = 0;
  for (int k = 0; k < 1000; ++k) {
    const std::uint64_t va = a.Next();
    EXPECT_EQ(va, b.Next());
    differ += va != c.Next();
  }
  // Two independent 64-bit streams agree at a position with probability 2^-64.
  EXPECT_EQ(differ, 1000);
}

}  // namespace
}  // namespace bpmcal
