#include <gtest/gtest.h>

#include "stereo/epipolar_filter.hpp"

namespace sg::stereo {

TEST(EpipolarFilter, KeepsSameRowMatchesInsideTheDisparityRange) {
  const EpipolarLimits lim = limits_for_depth_range(600.0, 0.06, 0.4, 0.9, 1.5, 0.0);
  EXPECT_NEAR(lim.min_disparity, 40.0, 1e-9);  // 600 * 0.06 / 0.9
  EXPECT_NEAR(lim.max_disparity, 90.0, 1e-9);  // 600 * 0.06 / 0.4
  const std::vector<PointPair> pairs = {
      {{100, 50}, {40, 50.5}},  // d = 60, row ok
      {{100, 50}, {40, 53}},    // row off by 3
      {{100, 50}, {90, 50}},    // d = 10: too far away
      {{200, 80}, {105, 80}},   // d = 95: too close
      {{300, 10}, {250, 8.6}},  // d = 50, row off by 1.4
  };
  const std::vector<int> kept = epipolar_filter(pairs, lim);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0], 0);
  EXPECT_EQ(kept[1], 4);
}

TEST(EpipolarFilter, RejectsAnImpossibleDepthRange) {
  EXPECT_THROW(limits_for_depth_range(600, 0.06, 0.9, 0.4), std::invalid_argument);
  EXPECT_THROW(limits_for_depth_range(600, 0.0, 0.4, 0.9), std::invalid_argument);
}

}  // namespace sg::stereo
