// The face of the workpiece model as seen through a homography: its outline and a grid inside.
#include "locate/locate_stages.hpp"

namespace sg::locate {

std::vector<cv::Point2f> face_outline(const WorkpieceModel& model, const cv::Matx33d& H) {
  std::vector<cv::Point2f> out;
  for (const auto& q : model.face_corners()) {
    const cv::Vec3d h = H * cv::Vec3d(1000.0 * q.x, 1000.0 * q.y, 1.0);
    out.emplace_back(static_cast<float>(h[0] / h[2]), static_cast<float>(h[1] / h[2]));
  }
  return out;
}

std::vector<cv::Point2d> face_grid(const WorkpieceModel& model, double fraction) {
  const double w = 1000.0 * model.face_width, h = 1000.0 * model.face_height;
  std::vector<cv::Point2d> out;
  for (int j = 0; j < 7; ++j)
    for (int i = 0; i < 9; ++i)
      out.emplace_back((i / 8.0 - 0.5) * fraction * w, (j / 6.0 - 0.5) * fraction * h);
  return out;
}

}  // namespace sg::locate
