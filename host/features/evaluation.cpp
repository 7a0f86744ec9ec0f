#include "features/evaluation.hpp"

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace sg::features {

cv::Matx33d read_homography(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open homography file " + path);
  std::vector<double> v;
  std::string tok;
  while (in >> tok) {
    size_t used = 0;
    double x = 0;
    try {
      x = std::stod(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != tok.size() || !std::isfinite(x))
      throw std::runtime_error("homography file " + path + ": '" + tok + "' is not a number");
    v.push_back(x);
  }
  if (v.size() != 9)
    throw std::runtime_error("homography file " + path + ": expected 9 numbers (3x3), found " +
                             std::to_string(v.size()));
  cv::Matx33d H(v.data());
  if (std::abs(cv::determinant(H)) < 1e-12 * std::max(1.0, cv::norm(H, cv::NORM_INF)))
    throw std::runtime_error("homography file " + path + ": the matrix is singular");
  return H;
}

cv::Point2f apply_homography(const cv::Matx33d& H, cv::Point2f p) {
  const cv::Vec3d q = H * cv::Vec3d(p.x, p.y, 1.0);
  return {static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2])};
}

namespace {

bool inside(cv::Point2f p, cv::Size s) {
  return p.x >= 0 && p.y >= 0 && p.x <= s.width - 1 && p.y <= s.height - 1;
}

// sqrt(|det J|) of the homography at p: the local isotropic scale change.
double local_scale(const cv::Matx33d& H, cv::Point2f p) {
  const double w = H(2, 0) * p.x + H(2, 1) * p.y + H(2, 2);
  const double u = H(0, 0) * p.x + H(0, 1) * p.y + H(0, 2);
  const double v = H(1, 0) * p.x + H(1, 1) * p.y + H(1, 2);
  const double j00 = (H(0, 0) * w - u * H(2, 0)) / (w * w),
               j01 = (H(0, 1) * w - u * H(2, 1)) / (w * w);
  const double j10 = (H(1, 0) * w - v * H(2, 0)) / (w * w),
               j11 = (H(1, 1) * w - v * H(2, 1)) / (w * w);
  return std::sqrt(std::abs(j00 * j11 - j01 * j10));
}

}  // namespace

Repeatability repeatability(const std::vector<cv::KeyPoint>& k1,
                            const std::vector<cv::KeyPoint>& k2, const cv::Matx33d& H,
                            cv::Size image1, cv::Size image2, const RepeatabilityCriterion& c) {
  Repeatability r;
  const cv::Matx33d Hi = H.inv();
  std::vector<int> idx1;
  std::vector<cv::Point2f> mapped;
  std::vector<double> scale;
  for (size_t i = 0; i < k1.size(); ++i) {
    const cv::Point2f q = apply_homography(H, k1[i].pt);
    if (!inside(q, image2)) continue;
    idx1.push_back(static_cast<int>(i));
    mapped.push_back(q);
    scale.push_back(local_scale(H, k1[i].pt));
  }
  std::vector<int> idx2;
  for (size_t j = 0; j < k2.size(); ++j)
    if (inside(apply_homography(Hi, k2[j].pt), image1)) idx2.push_back(static_cast<int>(j));
  r.common1 = static_cast<int>(idx1.size());
  r.common2 = static_cast<int>(idx2.size());
  // Candidate pairs through a grid over image 2 with cells of the distance tolerance.
  const double cell = std::max(1.0, c.max_distance_px);
  const int gw = static_cast<int>(image2.width / cell) + 1,
            gh = static_cast<int>(image2.height / cell) + 1;
  std::vector<std::vector<int>> grid(static_cast<size_t>(gw) * gh);
  for (int j : idx2) {
    const int gx = std::clamp(static_cast<int>(k2[j].pt.x / cell), 0, gw - 1);
    const int gy = std::clamp(static_cast<int>(k2[j].pt.y / cell), 0, gh - 1);
    grid[static_cast<size_t>(gy) * gw + gx].push_back(j);
  }
  std::vector<std::tuple<double, int, int>> cand;
  const double log_ratio = std::log(c.max_scale_ratio);
  for (size_t n = 0; n < idx1.size(); ++n) {
    const cv::Point2f q = mapped[n];
    const int gx = static_cast<int>(q.x / cell), gy = static_cast<int>(q.y / cell);
    for (int y = std::max(0, gy - 1); y <= std::min(gh - 1, gy + 1); ++y)
      for (int x = std::max(0, gx - 1); x <= std::min(gw - 1, gx + 1); ++x)
        for (int j : grid[static_cast<size_t>(y) * gw + x]) {
          const double d = std::hypot(k2[j].pt.x - q.x, k2[j].pt.y - q.y);
          if (d > c.max_distance_px) continue;
          const double expect = k1[idx1[n]].size * scale[n];
          if (expect <= 0 || k2[j].size <= 0) continue;
          if (std::abs(std::log(k2[j].size / expect)) > log_ratio) continue;
          cand.emplace_back(d, idx1[n], j);
        }
  }
  std::sort(cand.begin(), cand.end());
  std::vector<char> used1(k1.size(), 0), used2(k2.size(), 0);
  for (const auto& [d, i, j] : cand) {
    if (used1[i] || used2[j]) continue;
    used1[i] = used2[j] = 1;
    ++r.correspondences;
  }
  const int denom = std::min(r.common1, r.common2);
  r.repeatability = denom > 0 ? static_cast<double>(r.correspondences) / denom : 0.0;
  return r;
}

int count_correct_matches(const std::vector<cv::KeyPoint>& k1, const std::vector<cv::KeyPoint>& k2,
                          const std::vector<cv::DMatch>& matches, const cv::Matx33d& H,
                          double max_error_px, const std::vector<unsigned char>* mask) {
  int n = 0;
  for (size_t i = 0; i < matches.size(); ++i) {
    if (mask && !(*mask)[i]) continue;
    const cv::Point2f q = apply_homography(H, k1[matches[i].queryIdx].pt);
    const cv::Point2f p = k2[matches[i].trainIdx].pt;
    if (std::hypot(q.x - p.x, q.y - p.y) < max_error_px) ++n;
  }
  return n;
}

cv::Mat draw_match_panels(const cv::Mat& image1, const std::vector<cv::KeyPoint>& k1,
                          const cv::Mat& image2, const std::vector<cv::KeyPoint>& k2,
                          const std::vector<cv::DMatch>& matches,
                          const std::vector<unsigned char>& inlier) {
  std::vector<cv::DMatch> kept;
  for (size_t i = 0; i < matches.size(); ++i)
    if (i < inlier.size() && inlier[i]) kept.push_back(matches[i]);
  cv::Mat before, after;
  cv::drawMatches(image1, k1, image2, k2, matches, before, cv::Scalar(0, 0, 255),
                  cv::Scalar::all(-1), {}, cv::DrawMatchesFlags::NOT_DRAW_SINGLE_POINTS);
  cv::drawMatches(image1, k1, image2, k2, kept, after, cv::Scalar(0, 200, 0), cv::Scalar::all(-1),
                  {}, cv::DrawMatchesFlags::NOT_DRAW_SINGLE_POINTS);
  cv::putText(before, "tentative: " + std::to_string(matches.size()), {10, 30},
              cv::FONT_HERSHEY_SIMPLEX, 0.9, cv::Scalar(0, 0, 255), 2);
  cv::putText(after, "inliers: " + std::to_string(kept.size()), {10, 30}, cv::FONT_HERSHEY_SIMPLEX,
              0.9, cv::Scalar(0, 200, 0), 2);
  cv::Mat out;
  cv::vconcat(before, after, out);
  return out;
}

}  // namespace sg::features
