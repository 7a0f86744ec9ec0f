// Stages 1-3 of locate: rectification, model matching, MSAC recognition of every instance.
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include <opencv2/features2d.hpp>

#include "features/matching.hpp"
#include "features/robust_model.hpp"
#include "target/locate_stages.hpp"

namespace sg::target {

RectifiedCamera RectifiedCamera::from(const calib::StereoCalibration& calib) {
  calib::StereoCalibration c = calib;
  if (!c.has_rectification()) calib::compute_rectification(c);
  RectifiedCamera r;
  r.f = c.P1.at<double>(0, 0);
  r.cx = c.P1.at<double>(0, 2);
  r.cy = c.P1.at<double>(1, 2);
  r.baseline = c.baseline();
  r.R1 = cv::Matx33d(c.R1);
  return r;
}

RectifyMaps RectifyMaps::from(const calib::StereoCalibration& calib, bool right_camera) {
  calib::StereoCalibration c = calib;
  if (!c.has_rectification()) calib::compute_rectification(c);
  RectifyMaps m;
  cv::initUndistortRectifyMap(right_camera ? c.K2 : c.K1, right_camera ? c.D2 : c.D1,
                              right_camera ? c.R2 : c.R1, right_camera ? c.P2 : c.P1, c.image_size,
                              CV_16SC2, m.map1, m.map2);
  return m;
}

cv::Mat rectify_grey(const RectifyMaps& maps, const cv::Mat& image) {
  cv::Mat g = image, out;
  if (image.channels() == 3) cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
  cv::remap(g, out, maps.map1, maps.map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return out;
}

const char* to_string(Reason r) {
  switch (r) {
    case Reason::none:
      return "none";
    case Reason::no_match:
      return "no_match";
    case Reason::too_few_inliers:
      return "too_few_inliers";
    case Reason::ambiguous:
      return "ambiguous";
    case Reason::out_of_depth_range:
      return "out_of_depth_range";
  }
  return "none";
}

std::vector<cv::DMatch> match_to_model(const WorkpieceModel& model, const features::Features& image,
                                       int norm, const RecogniseOptions& options) {
  std::vector<cv::DMatch> out;
  if (image.descriptors.empty() || model.descriptors.empty()) return out;
  if (image.descriptors.type() != model.descriptors.type() ||
      image.descriptors.cols != model.descriptors.cols)
    throw std::invalid_argument("locate: image descriptors do not fit the model's (" +
                                std::string(features::to_string(model.descriptor)) + ")");
  // k nearest neighbours; the ratio test is against the nearest one on ANOTHER face point (the
  // model holds each face point several times, once per simulated view).
  cv::BFMatcher bf(norm);
  std::vector<std::vector<cv::DMatch>> knn;
  bf.knnMatch(image.descriptors, model.descriptors, knn, options.knn);
  const double r2 = options.same_point_m * options.same_point_m;
  for (const auto& k : knn) {
    if (k.empty()) continue;
    const cv::Point3f& best = model.object_points[static_cast<size_t>(k[0].trainIdx)];
    bool pass = true;
    for (size_t j = 1; j < k.size(); ++j) {
      const cv::Point3f d = model.object_points[static_cast<size_t>(k[j].trainIdx)] - best;
      if (d.dot(d) <= r2) continue;
      pass = k[0].distance < options.ratio * k[j].distance;
      break;
    }
    if (pass) out.push_back(k[0]);
  }
  return out;
}

namespace {

double cross(cv::Point2f a, cv::Point2f b, cv::Point2f c) {
  return static_cast<double>(b.x - a.x) * (c.y - b.y) -
         static_cast<double>(b.y - a.y) * (c.x - b.x);
}

// A plausible projection of the face: convex, same orientation as the model (no mirror image),
// sides not degenerate.
bool plausible(const std::vector<cv::Point2f>& q, const RecogniseOptions& o) {
  double smin = 1e18, smax = 0;
  for (int i = 0; i < 4; ++i) {
    if (!(cross(q[i], q[(i + 1) % 4], q[(i + 2) % 4]) > 0)) return false;
    const double s = cv::norm(q[(i + 1) % 4] - q[i]);
    smin = std::min(smin, s);
    smax = std::max(smax, s);
  }
  return smin >= o.min_side_px && smax <= o.max_anisotropy * smin;
}

// MSAC inside overlapping windows of the image (a workpiece covers one of them, the outliers
// spread over all), the best window's homography then re-scored and refined on every match.
features::ModelFit fit_local(const std::vector<cv::Point2f>& p1, const std::vector<cv::Point2f>& p2,
                             cv::Size image, const RecogniseOptions& o) {
  features::RobustOptions ro;
  ro.threshold_px = o.ransac_px;
  ro.max_iterations = 500;
  const int win = std::max(32, o.window_px), step = win / 2;
  features::ModelFit best;
  for (int y0 = 0; y0 == 0 || y0 + step < image.height; y0 += step)
    for (int x0 = 0; x0 == 0 || x0 + step < image.width; x0 += step) {
      const cv::Rect2f w(static_cast<float>(x0), static_cast<float>(y0), static_cast<float>(win),
                         static_cast<float>(win));
      std::vector<cv::Point2f> a, b;
      for (size_t i = 0; i < p2.size(); ++i)
        if (w.contains(p2[i])) {
          a.push_back(p1[i]);
          b.push_back(p2[i]);
        }
      if (static_cast<int>(a.size()) < o.min_inliers) continue;
      // OpenCV's classic RANSAC here: its USAC/MSAC (features::fit_model) returns no model on
      // these small, clean sets (seen with 18 true pairs on a simulated part).
      std::vector<uchar> mask;
      const cv::Mat h =
          cv::findHomography(a, b, cv::RANSAC, o.ransac_px, mask, ro.max_iterations, ro.confidence);
      const int n = h.empty() ? 0 : cv::countNonZero(mask);
      if (n > best.inliers) {
        best.ok = true;
        best.inliers = n;
        h.convertTo(cv::Mat(3, 3, CV_64F, best.H.val), CV_64F);
      }
    }
  if (!best.ok) return best;
  // Re-score on all matches and refine by least squares on the inliers (twice).
  features::ModelFit out = best;
  for (int round = 0; round < 2; ++round) {
    const std::vector<double> e = features::transfer_errors(p1, p2, out.H);
    std::vector<cv::Point2f> a, b;
    out.inlier.assign(p1.size(), 0);
    for (size_t i = 0; i < p1.size(); ++i)
      if (e[i] < o.ransac_px) {
        out.inlier[i] = 1;
        a.push_back(p1[i]);
        b.push_back(p2[i]);
      }
    out.inliers = static_cast<int>(a.size());
    cv::Matx33d H;
    if (round == 0 && a.size() >= 4 &&
        features::fit_least_squares(a, b, features::Model::homography, H))
      out.H = H;
  }
  out.ok = out.inliers >= 4;
  return out;
}

}  // namespace

std::vector<Detection> recognise(const WorkpieceModel& model, const features::Features& image,
                                 const std::vector<cv::DMatch>& matches, cv::Size image_size,
                                 const RecogniseOptions& options, Reason* why) {
  std::vector<Detection> out;
  Reason reason = Reason::none;
  std::vector<cv::DMatch> remaining = matches;
  std::vector<cv::Point2f> corners_mm;
  for (const auto& c : model.face_corners()) corners_mm.emplace_back(c.x * 1000.f, c.y * 1000.f);
  const cv::Rect frame(0, 0, image_size.width, image_size.height);
  for (int attempt = 0; attempt < 2 * options.max_instances; ++attempt) {
    if (static_cast<int>(out.size()) >= options.max_instances) break;
    if (static_cast<int>(remaining.size()) < options.min_matches) {
      if (attempt == 0) reason = Reason::no_match;
      break;
    }
    std::vector<cv::Point2f> p1, p2;
    for (const auto& m : remaining) {
      const cv::Point3f& q = model.object_points[static_cast<size_t>(m.trainIdx)];
      p1.emplace_back(q.x * 1000.f, q.y * 1000.f);
      p2.push_back(image.keypoints[static_cast<size_t>(m.queryIdx)].pt);
    }
    const features::ModelFit fit = fit_local(p1, p2, image_size, options);
    if (!fit.ok || fit.inliers < options.min_inliers) {
      if (reason == Reason::none) reason = Reason::too_few_inliers;
      break;
    }
    Detection d;
    d.H = fit.H;
    std::vector<cv::DMatch> rest;
    double sq = 0;
    const std::vector<double> err = features::transfer_errors(p1, p2, fit.H);
    for (size_t i = 0; i < remaining.size(); ++i) {
      if (fit.inlier[i]) {
        d.inliers.push_back(remaining[i]);
        sq += err[i] * err[i];
      } else {
        rest.push_back(remaining[i]);
      }
    }
    d.transfer_rms_px = std::sqrt(sq / std::max<size_t>(1, d.inliers.size()));
    cv::perspectiveTransform(corners_mm, d.outline, cv::Mat(fit.H));
    if (!plausible(d.outline, options)) {
      if (reason == Reason::none) reason = Reason::ambiguous;
      remaining = std::move(rest);
      continue;
    }
    // Drop every match inside this instance's outline (its outliers are no other instance).
    std::vector<cv::DMatch> outside;
    for (const auto& m : rest)
      if (cv::pointPolygonTest(d.outline, image.keypoints[static_cast<size_t>(m.queryIdx)].pt,
                               true) < -2.0)
        outside.push_back(m);
    remaining = std::move(outside);
    d.region = cv::boundingRect(d.outline) & frame;
    if (d.region.empty()) continue;
    out.push_back(std::move(d));
    reason = Reason::none;
  }
  if (why) *why = out.empty() ? (reason == Reason::none ? Reason::no_match : reason) : Reason::none;
  return out;
}

}  // namespace sg::target
