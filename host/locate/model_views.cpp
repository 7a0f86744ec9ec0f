#include "locate/model_views.hpp"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sg::locate {

double max_view_angle_deg(const calib::StereoCalibration& rig, const cv::Affine3d& T_base_cam,
                          double max_depth_m) {
  if (rig.K1.empty() || rig.image_size.area() == 0)
    throw std::invalid_argument("view angle: the calibration has no left camera");
  if (!(max_depth_m > 0)) throw std::invalid_argument("view angle: the depth range must be > 0 m");
  const double height = T_base_cam.translation()[2];
  if (!(height > 0))
    throw std::invalid_argument(
        "view angle: the camera is not above the base's XY plane (T_base_cam z " +
        std::to_string(height) + " m)");
  constexpr int kSteps = 16;
  std::vector<cv::Point2f> px;
  for (int i = 0; i <= kSteps; ++i)
    for (int j = 0; j <= kSteps; ++j)
      px.emplace_back(static_cast<float>(rig.image_size.width * i) / kSteps,
                      static_cast<float>(rig.image_size.height * j) / kSteps);
  std::vector<cv::Point2f> norm;  // normalised image coordinates, distortion removed
  cv::undistortPoints(px, norm, rig.K1, rig.D1);
  const cv::Matx33d R = T_base_cam.rotation();
  double worst = -1;
  for (const cv::Point2f& p : norm) {
    // The ray at unit depth; it meets the plane z = 0 at depth height / -d[2].
    const cv::Vec3d d = R * cv::Vec3d(p.x, p.y, 1.0);
    if (!(d[2] < 0) || height > -d[2] * max_depth_m) continue;  // never, or beyond the range
    worst = std::max(worst, std::acos(std::min(1.0, -d[2] / cv::norm(d))) * 180.0 / CV_PI);
  }
  if (worst < 0)
    throw std::invalid_argument(
        "view angle: no line of sight of the left camera meets the base's XY plane within " +
        std::to_string(max_depth_m) + " m depth (camera " + std::to_string(height) +
        " m above it)");
  return worst;
}

std::vector<double> tilts_for_view_angle(double max_view_deg) {
  if (!(max_view_deg >= 0 && max_view_deg <= 90))
    throw std::invalid_argument("view angle " + std::to_string(max_view_deg) +
                                " deg: must be in [0, 90]");
  static constexpr double kLadder[] = {35.0, 55.0, 70.0, 78.0};
  std::vector<double> tilts;
  for (double t : kLadder) {
    tilts.push_back(t);
    if (t >= max_view_deg) break;
  }
  return tilts;
}

bool views_cover(const std::vector<double>& tilts_deg, double max_view_deg) {
  double have = 0;
  for (double t : tilts_deg) have = std::max(have, t);
  return !tilts_deg.empty() && have >= tilts_for_view_angle(max_view_deg).back() - 5.0;
}

}  // namespace sg::locate
