#include "locate/face_template.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace sg::locate {
namespace {

cv::Mat halve(const cv::Mat& m) {
  cv::Mat h;
  cv::resize(m(cv::Rect(0, 0, m.cols & ~1, m.rows & ~1)), h, {}, 0.5, 0.5, cv::INTER_AREA);
  return h;
}

}  // namespace

void prepare_face_halvings(WorkpieceModel& model) {
  model.face_halvings.clear();
  cv::Mat m = model.face_image;
  while (!m.empty() && m.cols >= 32 && m.rows >= 32) {
    m = halve(m);
    model.face_halvings.push_back(m);
  }
}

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
  // Down by 2^L or more: halved L times first (2 x 2 area averaging, OpenCV's integer fast
  // path; the model's prepared halvings when it has them), then the rest of the way. The general
  // area path from the 320 px face image cost 0.48 M instructions per template, and a tracking
  // pair samples about 9. Each halving's pixel covers 2 x 2 of the level above exactly (an odd
  // last column or row is dropped), so the level spans rx, ry x the face.
  const cv::Mat& src0 = model.face_image;
  int L = 0;
  while ((2 << L) <= std::min(src0.cols / fw, src0.rows / fh)) ++L;
  cv::Mat src = src0;
  double rx = 1, ry = 1;
  if (L >= 1 && mx >= 1 && my >= 1) {
    if (static_cast<int>(model.face_halvings.size()) >= L)
      src = model.face_halvings[static_cast<size_t>(L - 1)];
    else
      for (int i = 0; i < L; ++i) src = halve(src);
    rx = static_cast<double>(1 << L) * src.cols / src0.cols;
    ry = static_cast<double>(1 << L) * src.rows / src0.rows;
  }
  cv::Mat face;
  cv::resize(src, face, {fw, fh}, 0, 0, fw < src.cols ? cv::INTER_AREA : cv::INTER_LINEAR);
  out.image = face(cv::Rect(mx, my, fw - 2 * mx, fh - 2 * my));
  const double px = rx * w / fw, py = ry * h / fh;  // face mm per template pixel
  out.to_face =
      cv::Matx33d(px, 0, -w / 2 + (mx + 0.5) * px, 0, -py, h / 2 - (my + 0.5) * py, 0, 0, 1);
  return true;
}

}  // namespace sg::locate
