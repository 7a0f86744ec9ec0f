#include "stereo/epipolar_filter.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sg::stereo {

EpipolarLimits limits_for_depth_range(double focal_px, double baseline_m, double z_min_m,
                                      double z_max_m, double max_row_difference, double margin) {
  if (!(z_min_m > 0) || !(z_max_m > z_min_m) || !(focal_px > 0) || !(baseline_m > 0))
    throw std::invalid_argument("depth range: need 0 < z_min < z_max, f > 0, baseline > 0");
  EpipolarLimits l;
  l.max_row_difference = max_row_difference;
  l.min_disparity = std::max(0.0, focal_px * baseline_m / z_max_m - margin);
  l.max_disparity = focal_px * baseline_m / z_min_m + margin;
  return l;
}

std::vector<int> epipolar_filter(const std::vector<PointPair>& pairs,
                                 const EpipolarLimits& limits) {
  std::vector<int> kept;
  for (int i = 0; i < static_cast<int>(pairs.size()); ++i) {
    const auto& p = pairs[static_cast<size_t>(i)];
    const double d = p.left.x - p.right.x;
    if (std::abs(p.left.y - p.right.y) <= limits.max_row_difference && d >= limits.min_disparity &&
        d <= limits.max_disparity)
      kept.push_back(i);
  }
  return kept;
}

}  // namespace sg::stereo
