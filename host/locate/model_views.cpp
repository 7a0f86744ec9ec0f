#include "locate/model_views.hpp"

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace sg::locate {

double max_view_angle_deg(const calib::StereoCalibration& rig, const cv::Matx33d& R_base_cam) {
  if (rig.K1.empty() || rig.image_size.area() == 0)
    throw std::invalid_argument("view angle: the calibration has no left camera");
  constexpr int kSteps = 16;
  std::vector<cv::Point2f> px;
  for (int i = 0; i <= kSteps; ++i)
    for (int j = 0; j <= kSteps; ++j)
      px.emplace_back(static_cast<float>(rig.image_size.width * i) / kSteps,
                      static_cast<float>(rig.image_size.height * j) / kSteps);
  std::vector<cv::Point2f> norm;  // normalised image coordinates, distortion removed
  cv::undistortPoints(px, norm, rig.K1, rig.D1);
  double worst = -1;
  for (const cv::Point2f& p : norm) {
    const cv::Vec3d d = R_base_cam * cv::normalize(cv::Vec3d(p.x, p.y, 1.0));
    if (!(d[2] < -1e-3)) continue;  // looks up or along the table: no part is seen there
    worst = std::max(worst, std::acos(std::min(1.0, -d[2])) * 180.0 / CV_PI);
  }
  if (worst < 0)
    throw std::invalid_argument(
        "view angle: no line of sight of the left camera meets the base's XY plane (is the "
        "hand-eye T_base_cam, the camera above the table?)");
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

}  // namespace sg::locate
