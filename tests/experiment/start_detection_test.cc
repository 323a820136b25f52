// Start detection by running average; expected indices worked out by hand in the comments.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/experiment/start_detection.h"

namespace bpmcal::experiment {
namespace {

TEST(RunningAverageTest, TrailingWindowGrowsAtTheBeginning) {
  // window 3: m0 = 3, m1 = (3+6)/2 = 4.5, m2 = (3+6+0)/3 = 3, m3 = (6+0+9)/3 = 5.
  EXPECT_THAT(RunningAverage({3, 6, 0, 9}, 3), ::testing::ElementsAre(3.0, 4.5, 3.0, 5.0));
}

TEST(StartDetectionTest, FlatThenRampStartsAtTheLastFlatPoint) {
  // F = 0 for i <= 4, then F = i - 4. With window 3 the trailing mean first rises at i = 5.
  std::vector<double> f = {0, 0, 0, 0, 0, 1, 2, 3, 4, 5};
  auto s = DetectStart(f, 3, 3);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(*s, 4u);
}

TEST(StartDetectionTest, NoiseBeforeContactIsNotAStart) {
  // F:  0.1 -0.1 0.1 -0.1 0 1 2 3 4 5, window 3:
  // m:  0.1  0  .0333 -.0333 0 .3 1 2 3 4 -> rises at i = 2 (run 1), 4, 5, 6 (run 3).
  // rise 3: first run of three increases ends at i = 6, so the start is 6 - 3 = 3.
  std::vector<double> f = {0.1, -0.1, 0.1, -0.1, 0, 1, 2, 3, 4, 5};
  auto s = DetectStart(f, 3, 3);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(*s, 3u);
  // rise 1 accepts the first noise rise (m1 = 0 -> m2 = .0333): start 1.
  EXPECT_EQ(*DetectStart(f, 3, 1), 1u);
}

TEST(StartDetectionTest, ARecordThatNeverRisesSteadilyHasNoStart) {
  auto s = DetectStart({0, 1, 0, 1, 0, 1, 0}, 1, 2);
  EXPECT_TRUE(absl::IsNotFound(s.status()));
  EXPECT_THAT(s.status().message(), ::testing::HasSubstr("never increases over 2 consecutive"));
  EXPECT_FALSE(DetectStart({}, 5, 5).ok());
}

}  // namespace
}  // namespace bpmcal::experiment
