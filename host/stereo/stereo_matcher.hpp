// Feature matches -> stable stereo pairs ("Workpiece Recognition and Grasping System Based on
// Binocular Stereo Vision", sec. 4.2): rectified left-right matches are kept by the epipolar
// constraint, then each kept match is re-matched by ZNCC region matching along its row (around the
// feature's disparity), refined to sub-pixel and left-right checked.
#pragma once

#include <vector>

#include "stereo/epipolar_filter.hpp"
#include "stereo/region_match.hpp"

namespace sg::stereo {

struct StereoMatchOptions {
  EpipolarLimits epipolar;
  RegionMatchOptions region;  // its min/max disparity are taken from `epipolar`
};

// One kept match, rectified coordinates.
struct StereoPoint {
  int index = -1;  // index into the input matches
  double xl = 0, yl = 0, xr = 0, disparity = 0;
  double score = 0, confidence = 0, disparity_sigma = 0;
};

struct StereoMatchCounts {
  int input = 0;       // matches given
  int epipolar = 0;    // after the row + disparity-range filter
  int region = 0;      // after region matching (texture, ZNCC score, peak inside the range)
  int left_right = 0;  // after the left-right consistency check (= kept)
};

struct StereoMatchResult {
  std::vector<StereoPoint> kept;
  StereoMatchCounts counts;
};

// `pairs` are in rectified coordinates of `left`/`right` (rectified images).
StereoMatchResult match_stereo(const cv::Mat& left, const cv::Mat& right,
                               const std::vector<PointPair>& pairs,
                               const StereoMatchOptions& options);

// The same with a matcher already built on the pair (reuse it for more points).
StereoMatchResult match_stereo(const RegionMatcher& matcher, const std::vector<PointPair>& pairs,
                               const EpipolarLimits& limits);

}  // namespace sg::stereo
