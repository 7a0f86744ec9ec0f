#include "track/detect.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

namespace sg::track {

namespace sf = sg::features;

cv::Point2f map_point(const cv::Matx33d& H, const cv::Point2f& p) {
  const cv::Vec3d q = H * cv::Vec3d(p.x, p.y, 1.0);
  return {static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2])};
}

namespace {

// A convex quadrilateral with the corners in the taught order (no fold, no twist).
bool convex(const std::array<cv::Point2f, 4>& c) {
  double sign = 0;
  for (int i = 0; i < 4; ++i) {
    const cv::Point2f a = c[(i + 1) % 4] - c[i], b = c[(i + 2) % 4] - c[(i + 1) % 4];
    const double z = static_cast<double>(a.x) * b.y - static_cast<double>(a.y) * b.x;
    if (z == 0) return false;
    if (sign == 0) sign = z;
    if ((z > 0) != (sign > 0)) return false;
  }
  return true;
}

// The taught patch aligned to the frame by ECC (an affine warp, or a homography for that model,
// started from the feature fit H: photo -> frame). The patch's pixel q sits at photo pixel q + crop
// origin; the frame is used at full resolution around the fit. Returns the refined photo -> frame
// map, or nullopt when ECC does not converge, correlates below min_cc, or the image lacks the
// patch's area.
std::optional<cv::Matx33d> refine_by_intensity(const cv::Mat& frame, const Target& t,
                                               const cv::Matx33d& H, bool homography, double min_cc,
                                               double* cc_out) {
  // The patch's footprint in the frame, with a margin for the warp to move.
  cv::Rect2f box;
  {
    float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
    for (const cv::Point2f& c : t.corners) {
      const cv::Point2f p = map_point(H, c);
      x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x),
      y1 = std::max(y1, p.y);
    }
    box = cv::Rect2f(x0, y0, x1 - x0, y1 - y0);
  }
  const int m = 8;
  const cv::Rect all(0, 0, frame.cols, frame.rows);
  const cv::Rect roi =
      cv::Rect(static_cast<int>(std::floor(box.x)) - m, static_cast<int>(std::floor(box.y)) - m,
               static_cast<int>(std::ceil(box.width)) + 2 * m,
               static_cast<int>(std::ceil(box.height)) + 2 * m) &
      all;
  if (roi.width < 16 || roi.height < 16) return std::nullopt;
  cv::Mat input;
  if (frame.channels() == 3)
    cv::cvtColor(frame(roi), input, cv::COLOR_BGR2GRAY);
  else if (frame.channels() == 4)
    cv::cvtColor(frame(roi), input, cv::COLOR_BGRA2GRAY);
  else
    input = frame(roi);
  // patch q -> photo (q + crop origin) -> frame (H) -> roi (- roi origin).
  const cv::Matx33d Tq(1, 0, t.crop.x, 0, 1, t.crop.y, 0, 0, 1);
  const cv::Matx33d Tr(1, 0, -roi.x, 0, 1, -roi.y, 0, 0, 1);
  const cv::Matx33d W0 = Tr * H * Tq;
  cv::Mat warp;
  cv::Mat(W0 * (1.0 / W0(2, 2))).rowRange(0, homography ? 3 : 2).convertTo(warp, CV_32F);
  double cc = 0;
  try {
    cc = cv::findTransformECC(
        t.patch, input, warp, homography ? cv::MOTION_HOMOGRAPHY : cv::MOTION_AFFINE,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 5, 1e-4), cv::noArray(),
        3);
  } catch (const cv::Exception&) {
    return std::nullopt;  // did not converge (or the images are degenerate)
  }
  if (cc_out) *cc_out = cc;
  if (!(cc >= min_cc)) return std::nullopt;
  cv::Matx33d W = cv::Matx33d::eye();
  for (int i = 0; i < warp.rows; ++i)
    for (int j = 0; j < 3; ++j) W(i, j) = warp.at<float>(i, j);
  return Tr.inv() * W * Tq.inv();
}

}  // namespace

TargetDetector::TargetDetector(Target target, const DetectOptions& options)
    : target_(std::move(target)),
      options_(options),
      extractor_(make_target_extractor(target_, options.extractor)),
      index_(target_.descriptors, options.index) {
  min_side_ =
      target_.detector == sf::Detector::surf ? sf::surf_min_image_side(options.extractor.surf) : 16;
}

Detection TargetDetector::detect(const cv::Mat& frame, cv::Rect region, int level) {
  if (frame.empty()) throw std::invalid_argument("empty frame");
  if (level < -4 || level > 4) throw std::invalid_argument("pyramid level must be -4..4");
  const cv::Rect all(0, 0, frame.cols, frame.rows);
  region = region.area() == 0 ? all : (region & all);
  Detection d;
  const double f = std::ldexp(1.0, level);  // frame pixels per searched pixel
  const int side = static_cast<int>(std::ceil(min_side_ * f));
  if (region.width < side || region.height < side) {
    d.why = "region too small for the detector";
    return d;
  }
  cv::Mat roi = frame(region), grey;
  if (roi.channels() == 3)
    cv::cvtColor(roi, grey, cv::COLOR_BGR2GRAY);
  else
    grey = roi;
  if (level != 0) {
    cv::Mat resampled;
    cv::resize(grey, resampled, cv::Size(), 1.0 / f, 1.0 / f,
               level > 0 ? cv::INTER_AREA : cv::INTER_LINEAR);
    grey = resampled;
  }
  sf::Features feats;
  try {
    feats = extractor_.extract(grey);
  } catch (const std::invalid_argument& e) {
    d.why = e.what();
    return d;
  }
  d.keypoints = static_cast<int>(feats.keypoints.size());
  if (feats.keypoints.empty()) {
    d.why = "no features in the region";
    return d;
  }
  const std::vector<cv::DMatch> matches = index_.match(feats.descriptors);
  d.matches = static_cast<int>(matches.size());
  const int needed = std::max(options_.min_inliers, options_.model == sf::Model::affine ? 3 : 4);
  if (d.matches < needed) {
    d.why = "too few matches (" + std::to_string(d.matches) + ")";
    return d;
  }
  std::vector<cv::Point2f> p_target, p_frame;
  p_target.reserve(matches.size());
  p_frame.reserve(matches.size());
  const cv::Point2f offset(static_cast<float>(region.x), static_cast<float>(region.y));
  const float ff = static_cast<float>(f);
  for (const cv::DMatch& m : matches) {
    p_target.push_back(target_.keypoints[m.trainIdx].pt);
    const cv::Point2f q = feats.keypoints[m.queryIdx].pt;
    // Pixel centres of a centre-aligned resampled image: x_full = (x + 0.5) f - 0.5.
    p_frame.push_back(cv::Point2f((q.x + 0.5f) * ff - 0.5f, (q.y + 0.5f) * ff - 0.5f) + offset);
  }
  sf::RobustOptions ro;
  ro.threshold_px = options_.inlier_px * f;
  const sf::ModelFit fit = sf::fit_model(p_target, p_frame, options_.model, ro);
  d.inliers = fit.ok ? fit.inliers : 0;
  if (!fit.ok || d.inliers < options_.min_inliers) {
    d.why = "too few inliers (" + std::to_string(d.inliers) + " of " + std::to_string(d.matches) +
            " matches, need " + std::to_string(options_.min_inliers) + ")";
    return d;
  }
  const double ratio = static_cast<double>(d.inliers) / d.matches;
  if (ratio < options_.min_inlier_ratio) {
    d.why = "inlier ratio " + std::to_string(ratio) + " too low";
    return d;
  }
  d.H = fit.H;
  for (int i = 0; i < 4; ++i) d.corners[i] = map_point(fit.H, target_.corners[i]);
  d.centre = map_point(fit.H, target_.centre);
  const cv::Matx22d A(fit.H(0, 0), fit.H(0, 1), fit.H(1, 0), fit.H(1, 1));
  cv::Vec2d sv;
  cv::SVD::compute(A, sv, cv::SVD::NO_UV);
  d.scale = std::sqrt(std::abs(cv::determinant(A)));
  if (!convex(d.corners) || cv::determinant(A) <= 0) {
    d.why = "the mapped target folds";
    return d;
  }
  if (d.scale < options_.min_scale || d.scale > options_.max_scale) {
    d.why = "implausible scale " + std::to_string(d.scale);
    return d;
  }
  if (sv[1] <= 0 || sv[0] / sv[1] > options_.max_anisotropy) {
    d.why = "implausible shear";
    return d;
  }
  d.found = true;
  d.confidence = ratio * std::min(1.0, d.inliers / (3.0 * options_.min_inliers));
  // The intensity refinement, at the frame's resolution, when the search level is near the
  // taught one (a coarse search's fit is only the start of a finer one).
  if (options_.refine && !target_.patch.empty() && level <= std::max(0, target_.level + 1)) {
    if (const auto Hr =
            refine_by_intensity(frame, target_, d.H, options_.model == sf::Model::homography,
                                options_.refine_min_cc, &d.refine_cc)) {
      const cv::Point2f c = map_point(*Hr, target_.centre);
      if (cv::norm(c - d.centre) <= options_.refine_max_shift_px) {
        d.H = *Hr;
        d.centre = c;
        for (int i = 0; i < 4; ++i) d.corners[i] = map_point(*Hr, target_.corners[i]);
        d.refined = true;
      }
    }
  }
  return d;
}

}  // namespace sg::track
