#include "locate/face_template.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace sg::locate {

bool sample_face_template(const WorkpieceModel& model, const cv::Matx33d& H, double k,
                          double margin, double max_side_px, FaceTemplate& out) {
  if (model.face_image.empty()) return false;
  const double w = 1000.0 * model.face_width, h = 1000.0 * model.face_height;  // mm
  auto apply = [&](double x, double y) {
    const cv::Vec3d p = H * cv::Vec3d(x, y, 1);
    return cv::Point2d(p[0] / p[2], p[1] / p[2]);
  };
  const cv::Point2d c = apply(0, 0), cx = apply(1, 0), cy = apply(0, 1);
  const double s = k * std::sqrt(std::abs((cx - c).cross(cy - c)));
  if (!std::isfinite(s) || w * s > max_side_px || h * s > max_side_px) return false;
  const int fw = static_cast<int>(std::lround(w * s)), fh = static_cast<int>(std::lround(h * s));
  const int mx = static_cast<int>(std::ceil(margin * fw));
  const int my = static_cast<int>(std::ceil(margin * fh));
  if (fw - 2 * mx < 12 || fh - 2 * my < 12) return false;
  cv::Mat face;
  cv::resize(model.face_image, face, {fw, fh}, 0, 0,
             fw < model.face_image.cols ? cv::INTER_AREA : cv::INTER_LINEAR);
  out.image = face(cv::Rect(mx, my, fw - 2 * mx, fh - 2 * my));
  out.to_face = cv::Matx33d(w / fw, 0, -w / 2 + (mx + 0.5) * w / fw, 0, -h / fh,
                            h / 2 - (my + 0.5) * h / fh, 0, 0, 1);
  return true;
}

}  // namespace sg::locate
