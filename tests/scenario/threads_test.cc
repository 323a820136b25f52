// The thread-count rule (solver/scenario/threads.h), shared by RunSimulation, bpmcal-sim and
// bpmcal-worker. Expected values follow from the rule's formula
// min(bound, usable cores, 1 + interactions / 2000), computed by hand per case.
#include "solver/scenario/threads.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace bpmcal {
namespace {

TEST(ThreadsForRun, TheReadmeDemoRunsOnOneThreadWhateverTheBound) {
  // examples/coarse-aerogel: 82 particles + 245 bonds = 327 interactions -> 1 + 0 = 1 thread,
  // also for `bpmcal-worker --threads 2` (the README line that was 40x slower on 2 threads).
  EXPECT_EQ(ThreadsForRun(2, 327), 1);
  EXPECT_EQ(ThreadsForRun(0, 327), 1);
  EXPECT_EQ(ThreadsForRun(64, 327), 1);
  EXPECT_EQ(ThreadsForRun(0, 0), 1);
  EXPECT_EQ(ThreadsForRun(-3, -5), 1);  // bad input is clamped, never 0 threads
}

TEST(ThreadsForRun, LargeScenesGetOneThreadPer2000InteractionsUpToTheCores) {
  const int cores = UsableCores();
  ASSERT_GE(cores, 1);
  // 3340 interactions (the paper's bead: 690 particles + 2650 bonds) -> 1 + 1 = 2 threads.
  EXPECT_EQ(ThreadsForRun(0, 3340), std::min(2, cores));
  EXPECT_EQ(ThreadsForRun(1, 3340), 1);  // the caller's bound wins
  // 10^7 interactions would want 5001 threads: capped at the usable cores, never above.
  EXPECT_EQ(ThreadsForRun(0, 10'000'000), ThreadLimit(0));
  EXPECT_EQ(ThreadsForRun(100'000, 10'000'000), cores);
  EXPECT_LE(ThreadLimit(0), cores);
}

TEST(ThreadLimit, NeverAboveTheUsableCores) {
  const int cores = UsableCores();
  EXPECT_EQ(ThreadLimit(cores + 7), cores);
  EXPECT_EQ(ThreadLimit(1), 1);
  EXPECT_GE(ThreadLimit(0), 1);
}

}  // namespace
}  // namespace bpmcal
