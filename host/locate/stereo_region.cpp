// Stages 4-5 of locate: stereo matches inside the recognised region, the edge centre.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "locate/locate_stages.hpp"

namespace sg::locate {
namespace {

// fit_disparity_plane on left points and their disparities.
bool fit_plane(const std::vector<cv::Point2f>& p, const std::vector<double>& d, cv::Vec3d& abc) {
  std::vector<size_t> use(p.size());
  for (size_t i = 0; i < use.size(); ++i) use[i] = i;
  for (int round = 0; round < 2; ++round) {
    if (use.size() < 3) return false;
    cv::Mat A(static_cast<int>(use.size()), 3, CV_64F), b(static_cast<int>(use.size()), 1, CV_64F);
    for (int i = 0; i < A.rows; ++i) {
      const size_t k = use[static_cast<size_t>(i)];
      A.at<double>(i, 0) = p[k].x;
      A.at<double>(i, 1) = p[k].y;
      A.at<double>(i, 2) = 1;
      b.at<double>(i) = d[k];
    }
    cv::Mat x;
    if (!cv::solve(A, b, x, cv::DECOMP_SVD)) return false;
    abc = {x.at<double>(0), x.at<double>(1), x.at<double>(2)};
    if (!std::isfinite(abc[0] + abc[1] + abc[2])) return false;
    std::vector<size_t> keep;
    for (size_t k : use)
      if (std::abs(abc[0] * p[k].x + abc[1] * p[k].y + abc[2] - d[k]) < 1.5) keep.push_back(k);
    if (keep.size() == use.size()) return true;
    use = std::move(keep);
  }
  return use.size() >= 3;
}

bool fit_disparity_plane(const std::vector<stereo::RegionMatch>& m, cv::Vec3d& abc) {
  std::vector<cv::Point2f> p;
  std::vector<double> d;
  for (const auto& r : m)
    if (r.ok()) {
      p.push_back(r.left);
      d.push_back(r.disparity);
    }
  return fit_plane(p, d, abc);
}

}  // namespace

bool fit_disparity_plane(const std::vector<StereoObservation>& observations, cv::Vec3d& abc) {
  std::vector<cv::Point2f> p;
  std::vector<double> d;
  for (const auto& o : observations) {
    p.push_back(o.left);
    d.push_back(o.left.x - o.xr);
  }
  return fit_plane(p, d, abc);
}

std::vector<StereoObservation> stereo_in_region(const stereo::RegionMatcher& matcher,
                                                const features::Features& image,
                                                const Detection& detection, StereoCounts* counts,
                                                double baseline_m) {
  const auto& in = detection.inliers;
  double dlo = matcher.options().min_disparity, dhi = matcher.options().max_disparity;
  if (baseline_m > 0) {
    // d = f B / z and s_max = f / (1000 z) px per face mm: d = 1000 B s_max.
    const cv::Vec3d c = detection.H * cv::Vec3d(0, 0, 1);
    const double w = c[2];
    const cv::Matx22d J((detection.H(0, 0) - c[0] * detection.H(2, 0) / w) / w,
                        (detection.H(0, 1) - c[0] * detection.H(2, 1) / w) / w,
                        (detection.H(1, 0) - c[1] * detection.H(2, 0) / w) / w,
                        (detection.H(1, 1) - c[1] * detection.H(2, 1) / w) / w);
    cv::Matx21d sv;
    cv::SVD::compute(J, sv, cv::SVD::NO_UV);
    const double d = 1000.0 * baseline_m * sv(0);
    if (std::isfinite(d) && d > 0) {
      dlo = std::max(dlo, 0.75 * d);
      dhi = std::min(dhi, 1.3 * d);
    }
    if (!(dhi > dlo)) {  // the prediction lies outside the depth range: keep the full range
      dlo = matcher.options().min_disparity;
      dhi = matcher.options().max_disparity;
    }
  }
  std::vector<stereo::RegionMatch> res(in.size());
  auto at = [&](size_t i) { return image.keypoints[static_cast<size_t>(in[i].queryIdx)].pt; };
  std::vector<bool> done(in.size(), false);
  // A spread sample searched over the whole disparity range (the epipolar limits of the depth
  // range) fixes the disparity plane; the rest is searched around that plane.
  const size_t sample = std::min<size_t>(in.size(), 16);
  for (size_t k = 0; k < sample; ++k) {
    const size_t i = k * in.size() / sample;
    res[i] = matcher.match_between(at(i), dlo, dhi);
    res[i].left = at(i);
    done[i] = true;
  }
  cv::Vec3d abc;
  const bool guided = fit_disparity_plane(res, abc);
  for (size_t i = 0; i < in.size(); ++i) {
    if (done[i]) continue;
    const cv::Point2f p = at(i);
    res[i] = guided ? matcher.match(p, abc[0] * p.x + abc[1] * p.y + abc[2])
                    : matcher.match_between(p, dlo, dhi);
    res[i].left = p;
  }
  std::vector<StereoObservation> out;
  StereoCounts c;
  for (size_t i = 0; i < in.size(); ++i) {
    ++c.tried;
    if (res[i].status == stereo::RegionStatus::range_edge) ++c.out_of_range;
    if (!res[i].ok()) continue;
    // A guided match far from the plane is a repeated texture or an occlusion: drop it.
    if (guided &&
        std::abs(abc[0] * res[i].left.x + abc[1] * res[i].left.y + abc[2] - res[i].disparity) > 1.5)
      continue;
    ++c.matched;
    out.push_back({in[i].trainIdx, res[i].left, res[i].xr, res[i].disparity_sigma});
  }
  if (counts) *counts = c;
  return out;
}

std::vector<StereoObservation> stereo_on_face_grid(const stereo::RegionMatcher& matcher,
                                                   const WorkpieceModel& model,
                                                   const Detection& detection,
                                                   const std::vector<StereoObservation>& guide) {
  std::vector<StereoObservation> out;
  // The keypoints' disparity plane guides the search.
  cv::Vec3d abc;
  const bool guided = fit_disparity_plane(guide, abc);
  for (const cv::Point2d& q : face_grid(model, 0.8)) {
    const cv::Vec3d h = detection.H * cv::Vec3d(q.x, q.y, 1.0);
    const cv::Point2f p(static_cast<float>(h[0] / h[2]), static_cast<float>(h[1] / h[2]));
    const double dp = guided ? abc[0] * p.x + abc[1] * p.y + abc[2] : 0;
    const stereo::RegionMatch m = guided ? matcher.match(p, dp) : matcher.match(p);
    if (!m.ok() || (guided && std::abs(m.disparity - dp) > 1.5)) continue;
    out.push_back({-1, p, m.xr, m.disparity_sigma});
  }
  return out;
}

std::optional<cv::Point2f> edge_centre(const cv::Mat& grey_left, const Detection& detection) {
  const cv::Rect roi = detection.region;
  if (roi.width < 8 || roi.height < 8) return std::nullopt;
  cv::Mat g;
  cv::normalize(grey_left(roi), g, 0, 255, cv::NORM_MINMAX);  // contrast enhancement
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::morphologyEx(g, g, cv::MORPH_OPEN, k);   // removes bright specks (noise)
  cv::morphologyEx(g, g, cv::MORPH_CLOSE, k);  // removes dark specks
  cv::Mat edges;
  cv::Canny(g, edges, 60, 160);
  cv::Mat mask = cv::Mat::zeros(roi.size(), CV_8U);
  std::vector<cv::Point> poly;
  for (const auto& p : detection.outline)
    poly.emplace_back(cvRound(p.x) - roi.x, cvRound(p.y) - roi.y);
  cv::fillConvexPoly(mask, poly, 255);
  cv::bitwise_and(edges, mask, edges);
  const cv::Moments mo = cv::moments(edges, true);
  if (mo.m00 < 20) return std::nullopt;
  return cv::Point2f(static_cast<float>(mo.m10 / mo.m00 + roi.x),
                     static_cast<float>(mo.m01 / mo.m00 + roi.y));
}

}  // namespace sg::locate
