// Detection of the taught target in one frame (the IATS paper, secs. 2.3 and 4.3):
//
//   features of the frame (within a region, optionally at a coarser pyramid level)
//   -> nearest neighbours among the target's descriptors (TargetIndex: FLANN k-d trees / popcount)
//   -> MSAC on the affine model of eq. 5 (or a homography) + least squares on the inliers
//   -> refined by intensity: the taught crop's pixels aligned to the frame (ECC, an affine warp
//      started from the feature fit), which removes the features' own localisation errors
//      (~0.05-0.1 px, and as much again that changes with the target's scale and shading)
//   -> the target's centre and corners in the frame, its inliers, a confidence
//
//   TargetDetector det(target);
//   Detection d = det.detect(frame);                       // the whole frame
//   Detection e = det.detect(frame, cv::Rect(200, 100, 240, 240), 1);   // a region, half size
//
// A frame without the target gives found == false (with the reason in `why`); a consensus that
// is too small, or a mapping that folds, shrinks or stretches the target beyond belief, is
// never reported as found.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <string>

#include "features/extractor.hpp"
#include "features/robust_model.hpp"
#include "track/target.hpp"
#include "track/target_index.hpp"

namespace sg::track {

struct DetectOptions {
  features::Model model = features::Model::affine;  // eq. 5; homography as an option
  double inlier_px = 3.0;                           // MSAC threshold in frame pixels
  int min_inliers = 10;                             // fewer: not found
  double min_inlier_ratio = 0.2;                    // inliers / tentative matches
  double min_scale = 0.1, max_scale = 10.0;         // frame size / taught size of the target
  double max_anisotropy = 4.0;                      // ratio of the mapping's singular values
  // The intensity refinement (targets taught with their patch): kept when the correlation
  // reaches refine_min_cc and the centre moves by at most refine_max_shift_px.
  bool refine = true;
  double refine_min_cc = 0.8;
  double refine_max_shift_px = 1.5;
  IndexOptions index;
  features::ExtractorOptions extractor;
};

struct Detection {
  bool found = false;
  cv::Point2f centre;                  // frame pixels (valid when found)
  std::array<cv::Point2f, 4> corners;  // tl, tr, br, bl of the taught crop, mapped
  cv::Matx33d H = cv::Matx33d::eye();  // taught-photo pixels -> frame pixels
  int keypoints = 0;                   // features extracted in the region
  int matches = 0;                     // tentative matches after the ratio test / cross-check
  int inliers = 0;
  double confidence = 0;  // in [0, 1]: inlier ratio x min(1, inliers / (3 min_inliers)); 0 if lost
  double scale = 0;       // sqrt |det| of the mapping's linear part
  bool refined = false;   // the intensity refinement was applied
  double refine_cc = 0;   // its correlation coefficient (when tried)
  std::string why;        // when not found: what failed
};

// Maps a taught-photo point into the frame with H (homogeneous division included).
cv::Point2f map_point(const cv::Matx33d& H, const cv::Point2f& p);

class TargetDetector {
 public:
  explicit TargetDetector(Target target, const DetectOptions& options = {});

  // Searches `region` of the frame (an empty rect: the whole frame; clipped to the frame),
  // resampled by 2^-level (level 0: full resolution, 1: half, -1: twice). Throws
  // std::invalid_argument for an empty frame or a level outside -4..4.
  Detection detect(const cv::Mat& frame, cv::Rect region = {}, int level = 0);

  const Target& target() const { return target_; }
  const DetectOptions& options() const { return options_; }
  // The smallest region side the detector can work on (at level 0).
  int min_region_side() const { return min_side_; }

 private:
  Target target_;
  DetectOptions options_;
  features::Extractor extractor_;
  TargetIndex index_;
  int min_side_ = 16;
};

}  // namespace sg::track
