#include "station/polar.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sg::station {

Eigen::Vector3d line_of_sight(double hz, double v) {
  return {std::cos(hz) * std::sin(v), std::sin(hz) * std::sin(v), std::cos(v)};
}

Eigen::Vector3d polar_to_local(double hz, double v, double s) {
  return s * line_of_sight(hz, v);
}

Eigen::Vector3d polar_to_world(const StationPose& pose, double hz, double v, double s) {
  return pose.position + pose.rotation * polar_to_local(hz, v, s);
}

Polar local_to_polar(const Eigen::Vector3d& p) {
  const double s = p.norm();
  double hz = std::atan2(p.y(), p.x());
  if (hz < 0) hz += 2 * std::numbers::pi;
  return {hz, std::acos(std::clamp(p.z() / s, -1.0, 1.0)), s};
}

}  // namespace sg::station
