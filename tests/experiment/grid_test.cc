// Common grid, interpolation, mean and sample standard deviation against hand values.
#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/experiment/grid.h"

namespace bpmcal::experiment {
namespace {

TEST(GridTest, InterpolatesLinearlyAndHoldsTheEnds) {
  Series s{{0, 1, 1, 3}, {0, 10, 20, 40}};
  EXPECT_EQ(Interpolate(s, -1), 0.0);
  EXPECT_EQ(Interpolate(s, 0.5), 5.0);
  EXPECT_EQ(Interpolate(s, 2.0), 30.0);  // right of the repeated x = 1 the last point (20) is used
  EXPECT_EQ(Interpolate(s, 5.0), 40.0);
}

TEST(GridTest, MeanAndSampleStdOverTheCommonRange) {
  // y = x on [0, 4] and y = 3x on [0, 2]: common range [0, 2]; grid 0, 0.5, ..., 2.
  // mean = 2x; sample std of {x, 3x} = |3x - x| / sqrt(2) = sqrt(2) x.
  std::vector<Series> s = {{{0, 4}, {0, 4}}, {{0, 1, 2}, {0, 3, 6}}};
  auto c = AverageOnGrid(s, 5);
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_EQ(c->x_size(), 5);
  for (int k = 0; k < 5; ++k) {
    const double x = 0.5 * k;
    EXPECT_EQ(c->x(k), x);
    EXPECT_NEAR(c->mean(k), 2 * x, 1e-15);
    EXPECT_NEAR(c->std(k), std::sqrt(2.0) * x, 1e-15);
  }
}

TEST(GridTest, OneSeriesHasZeroSpread) {
  auto c = AverageOnGrid({{{0, 1}, {1, 2}}}, 3);
  ASSERT_TRUE(c.ok());
  EXPECT_THAT(c->mean(), ::testing::ElementsAre(1.0, 1.5, 2.0));
  EXPECT_THAT(c->std(), ::testing::ElementsAre(0.0, 0.0, 0.0));
}

TEST(GridTest, RefusesWhatCannotBeAveraged) {
  EXPECT_FALSE(AverageOnGrid({}, 10).ok());
  EXPECT_FALSE(AverageOnGrid({{{0, 1}, {0, 1}}}, 1).ok());
  EXPECT_FALSE(AverageOnGrid({{{0, 0}, {0, 1}}}, 10).ok());                    // no length
  EXPECT_FALSE(AverageOnGrid({{{1, 0}, {0, 1}}}, 10).ok());                    // x decreases
  EXPECT_FALSE(AverageOnGrid({{{0, 1}, {0, 1}}, {{2, 3}, {0, 1}}}, 10).ok());  // disjoint
}

}  // namespace
}  // namespace bpmcal::experiment
