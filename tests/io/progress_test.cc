#include "solver/io/progress.h"

#include <cstdio>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/io/test_files.h"

namespace bpmcal {
namespace {

RunProgress Sample(double fraction) {
  RunProgress p;
  p.steps = 1000;
  p.fraction = fraction;
  p.model_time_s = 1e-3;
  p.piston_force_n = 12.5;
  p.displacement_m = 1e-4;
  p.steps_per_s = 1234;
  return p;
}

TEST(ProgressPrinter, DescribeShowsPercentTimeForceDisplacementRate) {
  // 0.5 -> 50.0 %, 1e-4 m -> 0.1000 mm; fractions outside [0, 1] are clamped.
  EXPECT_EQ(ProgressPrinter::Describe(Sample(0.5)),
            " 50.0 %  t 1.0000e-03 s  F   12.500 N  d 0.1000 mm  1234 steps/s");
  EXPECT_THAT(ProgressPrinter::Describe(Sample(1.7)), ::testing::StartsWith("100.0 %"));
}

// Issue 7 item 3: generating a large agglomerate takes seconds before step 0; the user sees
// the packing advance instead of a bar stuck at 0 %.
TEST(ProgressPrinter, DescribeShowsPackingSweepsBeforeTheFirstStep) {
  RunProgress p;
  p.packing_sweeps = 32;
  p.packing_max_sweeps = 100000;
  EXPECT_EQ(ProgressPrinter::Describe(p), "packing the agglomerate: 32 of at most 100000 sweeps");
  p.steps = 1;  // once stepping, the usual line
  EXPECT_THAT(ProgressPrinter::Describe(p), ::testing::StartsWith("  0.0 %"));
}

TEST(ProgressPrinter, LinesModeIsThrottledAndQuietPrintsNothing) {
  testing_io::TempDir dir;
  std::FILE* f = std::fopen(dir.File("log").c_str(), "w");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(ProgressPrinter::ModeFor(f, false), ProgressPrinter::Mode::kLines);  // not a tty
  EXPECT_EQ(ProgressPrinter::ModeFor(f, true), ProgressPrinter::Mode::kQuiet);
  ProgressPrinter lines(f, ProgressPrinter::Mode::kLines, 3600.0);
  lines.Report(Sample(0.1));  // first report always prints
  lines.Report(Sample(0.2));  // within the hour: suppressed
  lines.Finish();
  ProgressPrinter quiet(f, ProgressPrinter::Mode::kQuiet);
  quiet.Report(Sample(0.3));
  std::fclose(f);
  EXPECT_EQ(testing_io::ReadAll(dir.File("log")),
            "progress  10.0 %  t 1.0000e-03 s  F   12.500 N  d 0.1000 mm  1234 steps/s\n");
}

}  // namespace
}  // namespace bpmcal

namespace bpmcal {
namespace {

TEST(ProgressBar, OneStyleFilledByFraction) {
  // 10 cells: 0.45 -> 4 filled (rounded down), 0.3 -> exactly 3 despite 0.3 * 10 = 2.999...;
  // fractions outside [0, 1] are clamped.
  EXPECT_EQ(ProgressBar(0.45, 10), "[####------]");
  EXPECT_EQ(ProgressBar(0.3, 10), "[###-------]");
  EXPECT_EQ(ProgressBar(-1.0, 4), "[----]");
  EXPECT_EQ(ProgressBar(1.7, 4), "[####]");
}

}  // namespace
}  // namespace bpmcal
