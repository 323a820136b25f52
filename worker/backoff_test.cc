#include "worker/backoff.h"

#include <gtest/gtest.h>

namespace bpmcal::worker {
namespace {

using std::chrono::milliseconds;

TEST(BackoffTest, DoublesUpToTheCapWithoutJitter) {
  // Expected by definition: 100, 200, 400, 800, then capped at 1000; exact (no jitter).
  Backoff b(milliseconds(100), milliseconds(1000), 0.0);
  EXPECT_EQ(b.Next().count(), 100);
  EXPECT_EQ(b.Next().count(), 200);
  EXPECT_EQ(b.Next().count(), 400);
  EXPECT_EQ(b.Next().count(), 800);
  EXPECT_EQ(b.Next().count(), 1000);
  EXPECT_EQ(b.Next().count(), 1000);
  b.Reset();
  EXPECT_EQ(b.Next().count(), 100);
}

TEST(BackoffTest, JitterStaysWithinItsFractionAndIsSeeded) {
  // Each delay must lie in nominal * [0.8, 1.2] (jitter 0.2); the same seed repeats the
  // sequence bit for bit, another seed gives a different one.
  Backoff a(milliseconds(1000), milliseconds(64000), 0.2, 7);
  Backoff b(milliseconds(1000), milliseconds(64000), 0.2, 7);
  Backoff c(milliseconds(1000), milliseconds(64000), 0.2, 8);
  int64_t nominal = 1000;
  bool differs = false;
  for (int i = 0; i < 6; ++i) {
    const int64_t da = a.Next().count();
    EXPECT_EQ(da, b.Next().count());
    differs |= (da != c.Next().count());
    EXPECT_GE(da, nominal * 8 / 10);
    EXPECT_LE(da, nominal * 12 / 10);
    nominal *= 2;
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace bpmcal::worker
