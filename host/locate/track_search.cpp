// Tracking's second seed (Locator::track): where the last pose's alignment did not hold, the
// face's predicted appearance searched for over the tracking area by normalised correlation, in
// a few turns about its normal.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "locate/face_template.hpp"
#include "locate/locate_stages.hpp"

namespace sg::locate {

std::optional<cv::Matx33d> search_face(const WorkpieceModel& model, const cv::Mat& grey,
                                       const cv::Matx33d& H, const cv::Rect& area, double min_score,
                                       const std::vector<double>& turns_deg) {
  if (model.face_image.empty() || grey.empty() || grey.type() != CV_8UC1) return std::nullopt;
  // Half resolution: a wider basin for the correlation peak and a quarter of the work; a face
  // under 48 px is searched at full resolution.
  const double size_px = std::sqrt(std::abs(cv::contourArea(face_outline(model, H))));
  if (!(size_px >= 16)) return std::nullopt;
  const double k = size_px >= 48 ? 0.5 : 1.0;
  const cv::Matx33d K(k, 0, 0.5 * k - 0.5, 0, k, 0.5 * k - 0.5, 0, 0, 1);
  // The area (at k) the face may have moved within.
  const cv::Rect a = area & cv::Rect(0, 0, grey.cols, grey.rows);
  if (a.empty()) return std::nullopt;
  cv::Mat image;
  cv::resize(grey, image, {}, k, k, cv::INTER_AREA);
  const cv::Rect ak =
      cv::Rect(cvFloor(a.x * k), cvFloor(a.y * k), cvCeil(a.width * k), cvCeil(a.height * k)) &
      cv::Rect(0, 0, image.cols, image.rows);
  cv::Mat searched;
  cv::GaussianBlur(image(ak), searched, {0, 0}, 1.0);
  // The template: the face image through H over the box of its inner 45 %, which holds face
  // pixels only for any in-plane rotation and the tilts locate accepts.
  WorkpieceModel inner = model;
  inner.face_width *= 0.45;
  inner.face_height *= 0.45;
  double best = -1;
  cv::Matx33d best_H;
  for (const double turn : turns_deg) {
    // The face turned about its centre (face mm), in its own plane.
    const double t = turn * CV_PI / 180, c = std::cos(t), s = std::sin(t);
    const cv::Matx33d Ht = H * cv::Matx33d(c, -s, 0, s, c, 0, 0, 0, 1);
    const cv::Matx33d Hk = K * Ht;
    const cv::Rect box = cv::boundingRect(face_outline(inner, Hk));
    if (box.width < 8 || box.height < 8) continue;
    FaceTemplate ft;
    if (!sample_face_template(model, Hk, 1.0, 0.0, 4.0 * std::max(box.width, box.height), ft))
      continue;
    const cv::Matx33d to_box = cv::Matx33d(1, 0, -box.x, 0, 1, -box.y, 0, 0, 1) * Hk * ft.to_face;
    cv::Mat templ;
    cv::warpPerspective(ft.image, templ, cv::Mat(to_box), box.size(), cv::INTER_LINEAR,
                        cv::BORDER_REPLICATE);
    if (searched.cols <= templ.cols || searched.rows <= templ.rows) continue;
    cv::GaussianBlur(templ, templ, {0, 0}, 1.0);
    cv::Mat score;
    cv::matchTemplate(searched, templ, score, cv::TM_CCOEFF_NORMED);
    double v = 0;
    cv::Point at;
    cv::minMaxLoc(score, nullptr, &v, nullptr, &at);
    if (!(v > best)) continue;
    best = v;
    // The template's top-left moves from box.tl() to ak.tl() + at (pixels at k).
    const cv::Point2d shift = cv::Point2d(ak.x + at.x - box.x, ak.y + at.y - box.y) * (1.0 / k);
    best_H = cv::Matx33d(1, 0, shift.x, 0, 1, shift.y, 0, 0, 1) * Ht;
  }
  if (!(best >= min_score)) return std::nullopt;
  return best_H;
}

}  // namespace sg::locate
