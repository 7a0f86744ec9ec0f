// Stage 3d of locate: candidates from the face's outline, for an image where the keypoints gave
// no instance (a face too small, too steep or too plain for its features to match). The
// quadrilaterals of outline_quads.cpp, each corner assignment that the face's rectangle projects
// to through a rigid pose, facing the camera within the depth range; ranked by a correlation of
// the inside with the face image (sparse first, then at 40 px), the best of each outline with its
// sides refitted to the edge pixels. ECC and the stereo checks (check_candidate) decide.
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "locate/face_template.hpp"
#include "locate/locate_stages.hpp"
#include "locate/outline_quads.hpp"

namespace sg::locate {
namespace {

double signed_area(const Quad& q) {
  double a = 0;
  for (size_t i = 0; i < q.size(); ++i) a += q[i].cross(q[(i + 1) % q.size()]);
  return 0.5 * a;
}

// Zero-mean normalised correlation of the image inside the outline (H: face mm -> pixels of
// `smooth`) with the face image at about 40 px across (`coarse`, sampled once): coarse enough for
// corners a pixel or two off.
double quick_score(const FaceTemplate& coarse, const cv::Mat& smooth, const cv::Matx33d& H) {
  cv::Mat patch, r;
  cv::warpPerspective(smooth, patch, cv::Mat(H * coarse.to_face), coarse.image.size(),
                      cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  cv::matchTemplate(patch, coarse.image, r, cv::TM_CCOEFF_NORMED);
  const double v = r.at<float>(0, 0);
  return std::isfinite(v) ? v : -1;
}

// The coarse face image at 8 x 8 points (face mm and value): a sparse correlation, cheap enough
// for every corner assignment, before the full one.
struct SparseFace {
  std::vector<cv::Point2d> at;
  std::vector<double> value;
};
SparseFace sparse_face(const FaceTemplate& coarse) {
  SparseFace f;
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 8; ++i) {
      const double u = (i + 0.5) * coarse.image.cols / 8.0 - 0.5;
      const double v = (j + 0.5) * coarse.image.rows / 8.0 - 0.5;
      const cv::Vec3d m = coarse.to_face * cv::Vec3d(u, v, 1);
      f.at.emplace_back(m[0], m[1]);
      f.value.push_back(coarse.image.at<uchar>(cvRound(v), cvRound(u)));
    }
  return f;
}
// Its correlation with the pyramid level of `levels` at which the face is about 40 px across.
double sparse_score(const SparseFace& f, const std::vector<cv::Mat>& levels, const cv::Matx33d& H,
                    double size_px) {
  size_t l = 0;
  while (l + 1 < levels.size() && size_px / static_cast<double>(1 << (l + 1)) >= 30) ++l;
  const cv::Mat& img = levels[l];
  const double k = 1.0 / static_cast<double>(1 << l);
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  const double n = static_cast<double>(f.at.size());
  for (size_t i = 0; i < f.at.size(); ++i) {
    const cv::Vec3d p = H * cv::Vec3d(f.at[i].x, f.at[i].y, 1);
    const int x = cvRound(k * (p[0] / p[2] + 0.5) - 0.5),
              y = cvRound(k * (p[1] / p[2] + 0.5) - 0.5);
    if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) return -1;
    const double a = img.at<uchar>(y, x), b = f.value[i];
    sx += a, sy += b, sxx += a * a, syy += b * b, sxy += a * b;
  }
  const double va = sxx - sx * sx / n, vb = syy - sy * sy / n;
  if (va <= 1e-6 || vb <= 1e-6) return -1;
  return (sxy - sx * sy / n) / std::sqrt(va * vb);
}

struct Scored {
  Detection det;
  double score = 0;
};

}  // namespace

std::vector<Detection> outline_candidates(const WorkpieceModel& model, const cv::Mat& grey,
                                          const cv::Rect& area, const stereo::RectifiedRig& cam,
                                          double z_min, double z_max, double min_side_px,
                                          double max_face_px, const OutlineOptions& o) {
  std::vector<Detection> out;
  if (!o.enabled || model.face_image.empty() || grey.empty() || area.area() == 0) return out;
  const cv::Rect roi = area & cv::Rect(0, 0, grey.cols, grey.rows);
  cv::Mat smooth, edges;
  cv::GaussianBlur(grey(roi), smooth, {0, 0}, o.blur_sigma);
  cv::Canny(smooth, edges, o.canny_low, o.canny_high, 3, true);
  const cv::Matx33d K(cam.focal(), 0, cam.cx() - roi.x, 0, cam.focal(), cam.cy() - roi.y, 0, 0, 1);
  const std::vector<Quad> raw =
      outline_quads(smooth, K, model.face_width, model.face_height, min_side_px, o);

  // The face's corners (face mm), their handedness in the image as seen from the front.
  std::vector<cv::Point3f> obj;
  Quad face_mm;
  for (const cv::Point3f& c : model.face_corners()) {
    obj.emplace_back(c.x, c.y, 0.f);
    face_mm.emplace_back(1000.f * c.x, 1000.f * c.y);
  }
  const bool front_clockwise = signed_area(face_outline(model, {1, 0, 0, 0, -1, 0, 0, 0, 1})) > 0;
  const cv::Matx33d K_full(cam.focal(), 0, cam.cx(), 0, cam.focal(), cam.cy(), 0, 0, 1);
  const cv::Matx33d K_inv = K_full.inv();
  const double max_px = max_face_px > 0 ? max_face_px : 1e9;
  // The smallest the face can appear: at z_max, foreshortened to a quarter of its area (75 deg).
  const double min_px = std::max(
      min_side_px, 0.5 * cam.focal() * std::sqrt(model.face_width * model.face_height) / z_max);

  std::vector<Quad> quads;
  for (Quad q : raw) {
    if (!cv::isContourConvex(q)) continue;
    const cv::Rect br = cv::boundingRect(q);
    const double area_px = std::abs(signed_area(q));
    if (std::max(br.width, br.height) < min_side_px || area_px < min_px * min_px ||
        std::sqrt(area_px) > max_px)
      continue;
    for (cv::Point2f& p : q) p += cv::Point2f(static_cast<float>(roi.x), static_cast<float>(roi.y));
    if ((signed_area(q) > 0) != front_clockwise) std::reverse(q.begin(), q.end());
    quads.push_back(q);
  }
  // The face image for quick_score, about 40 px across, its border (10 %) left out.
  FaceTemplate coarse;
  {
    const double pitch = 40.0 / (1000.0 * std::max(model.face_width, model.face_height));
    if (!sample_face_template(model, {pitch, 0, 0, 0, pitch, 0, 0, 0, 1}, 1.0, 0.1, 1e9, coarse))
      return out;
  }
  const SparseFace sparse = sparse_face(coarse);
  std::vector<cv::Mat> levels;
  cv::buildPyramid(smooth, levels, 4);
  std::vector<Scored> scored;
  const cv::Matx33d to_roi(1, 0, -roi.x, 0, 1, -roi.y, 0, 0, 1);  // image -> ROI pixels
  for (const Quad& q : quads) {
    const double size = std::sqrt(std::abs(signed_area(q)));
    std::vector<Scored> mine;
    // The 4 corner orders; 2 and 3 are 0 and 1 with the face turned half a turn: H R180.
    Quad order[4];
    cv::Matx33d H_order[4];
    for (int shift = 0; shift < 4; ++shift)
      for (int i = 0; i < 4; ++i) order[shift].push_back(q[static_cast<size_t>((i + shift) % 4)]);
    for (int shift = 0; shift < 2; ++shift) {
      H_order[shift] = cv::Matx33d(cv::getPerspectiveTransform(face_mm, order[shift]));
      H_order[shift + 2] = H_order[shift] * cv::Matx33d(-1, 0, 0, 0, -1, 0, 0, 0, 1);
    }
    for (int shift = 0; shift < 4; ++shift) {
      const Quad& img = order[shift];
      const cv::Matx33d& H_img = H_order[shift];
      const cv::Matx33d H_roi = to_roi * H_img;
      // The face's rectangle through a rigid pose must give this quadrilateral: a rectangle of
      // another aspect (the wrong corner assignment, or another object) does not fit one.
      // First the cheap test: K^-1 H's first two columns are orthogonal and of equal length for
      // a rigid pose.
      const cv::Matx33d M = K_inv * H_img;
      const cv::Vec3d m1(M(0, 0), M(1, 0), M(2, 0)), m2(M(0, 1), M(1, 1), M(2, 1));
      const double n1 = cv::norm(m1), n2 = cv::norm(m2);
      if (!(n1 > 0) || !(n2 > 0) || std::abs(m1.dot(m2)) > 0.15 * n1 * n2 ||
          std::abs(n1 / n2 - 1) > 0.15)
        continue;
      if (sparse_score(sparse, levels, H_roi, size) < o.min_score - 0.1) continue;
      // Its depth (face mm -> m) within the range, before the exact fit.
      const double z_quick = 1e-3 * M(2, 2) / (0.5 * (n1 + n2));
      if (std::abs(z_quick) < 0.7 * z_min || std::abs(z_quick) > 1.3 * z_max) continue;
      cv::Mat rvec, tvec;
      if (!cv::solvePnP(obj, img, K_full, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE))
        continue;
      std::vector<cv::Point2f> back;
      cv::projectPoints(obj, rvec, tvec, K_full, cv::noArray(), back);
      double sq = 0;
      for (int i = 0; i < 4; ++i) sq += std::pow(cv::norm(back[i] - img[i]), 2);
      if (std::sqrt(sq / 4) > std::max(1.0, o.max_shape_misfit * size)) continue;
      cv::Matx33d R;
      cv::Rodrigues(rvec, R);
      const cv::Vec3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
      if (t[2] < 0.8 * z_min || t[2] > 1.2 * z_max) continue;
      if (cv::Vec3d(R(0, 2), R(1, 2), R(2, 2)).dot(t) >= 0) continue;  // seen from behind
      Scored s;
      s.det.H = H_img;
      s.det.outline = img;
      s.det.region = cv::boundingRect(img) & cv::Rect(0, 0, grey.cols, grey.rows);
      s.score = quick_score(coarse, smooth, H_roi);
      if (s.score >= o.min_score) mine.push_back(std::move(s));
    }
    // A near-symmetric face: the assignments within a margin of the best one go on (ECC tells).
    std::sort(mine.begin(), mine.end(),
              [](const Scored& a, const Scored& b) { return a.score > b.score; });
    for (size_t i = 0; i < mine.size() && i < 2; ++i)
      if (i == 0 || mine[i].score >= mine[0].score - o.keep_second_within)
        scored.push_back(std::move(mine[i]));
  }
  std::sort(scored.begin(), scored.end(),
            [](const Scored& a, const Scored& b) { return a.score > b.score; });
  // The best of each outline and corner assignment (an outline is found more than once: by
  // several sources, a cycle from each of its segments), its sides refitted to the edge pixels.
  // The corners are compared in order: the second assignment of a near-symmetric face is another
  // candidate, not the same one.
  std::vector<cv::Point> edge_px;
  for (Scored& c : scored) {
    if (static_cast<int>(out.size()) >= o.max_candidates) break;
    const Quad& q = c.det.outline;
    const double size = std::sqrt(std::abs(signed_area(q)));
    bool same = false;
    for (const Detection& other : out) {
      double far = 0;
      for (int i = 0; i < 4; ++i) far = std::max(far, double(cv::norm(q[i] - other.outline[i])));
      if (far < std::max(2.0, 0.1 * size)) same = true;
    }
    if (same) continue;
    Quad local = q;
    for (cv::Point2f& p : local)
      p -= cv::Point2f(static_cast<float>(roi.x), static_cast<float>(roi.y));
    const cv::Rect grow = (cv::boundingRect(local) + cv::Size(8, 8) - cv::Point(4, 4)) &
                          cv::Rect(0, 0, roi.width, roi.height);
    cv::findNonZero(edges(grow), edge_px);
    for (cv::Point& e : edge_px) e += grow.tl();
    Quad refined = refine_outline(local, edge_px, o.side_band_px);
    for (cv::Point2f& p : refined)
      p += cv::Point2f(static_cast<float>(roi.x), static_cast<float>(roi.y));
    if (cv::isContourConvex(refined)) {
      c.det.outline = refined;
      c.det.H = cv::Matx33d(cv::getPerspectiveTransform(face_mm, refined));
      c.det.region = cv::boundingRect(refined) & cv::Rect(0, 0, grey.cols, grey.rows);
    }
    out.push_back(std::move(c.det));
  }
  return out;
}

}  // namespace sg::locate
