// The epipolar ("polar line") constraint on a rectified pair: a correct left-right match lies on
// the same row, and its disparity is inside the range the working depth range allows.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace sg::stereo {

// A left-right correspondence in rectified pixel coordinates.
struct PointPair {
  cv::Point2f left, right;
};

struct EpipolarLimits {
  double max_row_difference = 2.0;  // |y_left - y_right| allowed (px)
  double min_disparity = 0.0;       // x_left - x_right, px
  double max_disparity = 128.0;
};

// Disparity range d = f * B / Z for depths in [z_min, z_max] (m), widened by `margin` px.
// f in px (rectified), baseline in m.
EpipolarLimits limits_for_depth_range(double focal_px, double baseline_m, double z_min_m,
                                      double z_max_m, double max_row_difference = 2.0,
                                      double margin = 2.0);

// Indices of the pairs that satisfy the limits, in input order.
std::vector<int> epipolar_filter(const std::vector<PointPair>& pairs, const EpipolarLimits& limits);

}  // namespace sg::stereo
