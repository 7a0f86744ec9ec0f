// Region matching along the epipolar line of a rectified pair: the (2h+1)^2 window around a left
// point is compared by ZNCC with windows on the same row of the right image; the best integer
// disparity is refined to sub-pixel by a parabola through the scores around the peak; the
// right window found is searched back in the left image (left-right consistency check). A
// second, smaller window must find the same disparity ("stable pair"): near a depth edge the
// two windows see different mixtures of foreground and background and disagree. Four windows
// shifted left, right, up and down from the point must agree too ("shiftable windows"): at a
// depth edge the one that lies on the other surface finds the other disparity.
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <string>

namespace sg::stereo {

struct RegionMatchOptions {
  int half_window = 5;         // window side is 2*half_window+1 px
  double min_disparity = 0.0;  // search range of the full search (px)
  double max_disparity = 64.0;
  double search_radius = 3.0;        // half-width of the search around a disparity guess (px)
  double min_score = 0.8;            // ZNCC a match needs (-1..1)
  double lr_tolerance = 1.0;         // |d_left_to_right - d_right_to_left| allowed (px)
  double min_texture = 2.0;          // std-dev (grey levels) a left window needs
  double interpolation_sigma = 0.2;  // sub-pixel bias floor of the disparity uncertainty (px)
  int stability_half_window = 3;     // second window for the stability check (0 = off)
  double stability_tolerance = 0.5;  // |d_large - d_small| allowed (px)
  double edge_shift = 5.0;           // offset of the four shifted windows (px; 0 = no edge check)
  double edge_tolerance = 0.75;      // |d_shifted - d| allowed (px)
};

enum class RegionStatus {
  ok,
  border,
  flat,
  low_score,
  range_edge,
  unstable,
  left_right,
  depth_edge
};
const char* to_string(RegionStatus s);

struct RegionMatch {
  RegionStatus status = RegionStatus::border;
  cv::Point2f left;            // the query point (rectified px)
  double xr = 0;               // matched right x on the same row (rectified px, sub-pixel)
  double disparity = 0;        // left.x - xr
  double score = 0;            // ZNCC at the integer peak
  double confidence = 0;       // 0..1: score times peak distinctiveness (1 - second / best margin)
  double disparity_sigma = 0;  // 1-sigma disparity uncertainty (px), from peak curvature + noise
  bool ok() const { return status == RegionStatus::ok; }
};

// Holds the two rectified images (converted once to float grey) and matches points in them.
class RegionMatcher {
 public:
  // left/right: rectified, same size, 8-bit grey or BGR (or CV_32F grey).
  RegionMatcher(const cv::Mat& left, const cv::Mat& right, RegionMatchOptions options = {});

  // Searches the full disparity range [min_disparity, max_disparity].
  RegionMatch match(cv::Point2f left) const;
  // Searches disparity_guess +- search_radius (clipped to the full range).
  RegionMatch match(cv::Point2f left, double disparity_guess) const;
  // Searches [dlo, dhi] (clipped to the full range): epipolar limits narrower than the options'.
  RegionMatch match_between(cv::Point2f left, double dlo, double dhi) const;

  const RegionMatchOptions& options() const { return opt_; }

 private:
  RegionMatch match_range(cv::Point2f left, double dlo, double dhi) const;
  bool shifted_windows_agree(cv::Point2f left, double disparity) const;
  cv::Mat left_, right_;
  RegionMatchOptions opt_;
};

}  // namespace sg::stereo
