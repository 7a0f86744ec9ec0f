#include "stereo/stereo_matcher.hpp"

namespace sg::stereo {

StereoMatchResult match_stereo(const cv::Mat& left, const cv::Mat& right,
                               const std::vector<PointPair>& pairs,
                               const StereoMatchOptions& options) {
  RegionMatchOptions ro = options.region;
  ro.min_disparity = options.epipolar.min_disparity;
  ro.max_disparity = options.epipolar.max_disparity;
  const RegionMatcher matcher(left, right, ro);
  return match_stereo(matcher, pairs, options.epipolar);
}

StereoMatchResult match_stereo(const RegionMatcher& matcher, const std::vector<PointPair>& pairs,
                               const EpipolarLimits& limits) {
  StereoMatchResult r;
  r.counts.input = static_cast<int>(pairs.size());
  const std::vector<int> kept = epipolar_filter(pairs, limits);
  r.counts.epipolar = static_cast<int>(kept.size());
  for (int i : kept) {
    const PointPair& p = pairs[static_cast<size_t>(i)];
    const RegionMatch m = matcher.match(p.left, p.left.x - p.right.x);
    if (m.status == RegionStatus::ok || m.status == RegionStatus::left_right) ++r.counts.region;
    if (!m.ok()) continue;
    ++r.counts.left_right;
    r.kept.push_back(
        {i, p.left.x, p.left.y, m.xr, m.disparity, m.score, m.confidence, m.disparity_sigma});
  }
  return r;
}

}  // namespace sg::stereo
