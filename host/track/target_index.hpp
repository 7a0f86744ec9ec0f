// Nearest-neighbour search of frame descriptors among the target's (the IATS paper, sec. 2.3):
// built once per target, queried every frame.
//
//   float descriptors (SURF-64, SIFT): a FLANN forest of randomised k-d trees searched
//                                      best-bin-first (Muja and Lowe)
//   binary descriptors (FREAK, ORB):   our exact SIMD popcount matcher (features/matching.hpp),
//                                      or FLANN's LSH on request
// A match survives Lowe's ratio test and, with cross_check, must also be the nearest frame
// descriptor of its target descriptor (exact with the popcount matcher; with FLANN, the nearest
// among the frame descriptors whose approximate nearest neighbour it is).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/flann.hpp>

#include <memory>
#include <vector>

namespace sg::track {

struct IndexOptions {
  bool binary_lsh = false;  // binary descriptors: FLANN LSH instead of the exact popcount search
  int kd_trees = 4;
  int checks = 64;     // leaves visited per query (best-bin-first / LSH)
  float ratio = 0.8f;  // d1 < ratio * d2
  bool cross_check = true;
};

class TargetIndex {
 public:
  // descriptors: the target's (CV_8U binary or CV_32F float), one row per keypoint.
  explicit TargetIndex(const cv::Mat& descriptors, const IndexOptions& options = {});
  TargetIndex(TargetIndex&&) noexcept;
  TargetIndex& operator=(TargetIndex&&) noexcept;
  ~TargetIndex();

  // Matches of frame descriptors (queryIdx) to target descriptors (trainIdx).
  std::vector<cv::DMatch> match(const cv::Mat& frame_descriptors) const;

  bool binary() const { return binary_; }

 private:
  cv::Mat train_;
  IndexOptions options_;
  bool binary_ = false;
  std::unique_ptr<cv::flann::Index> flann_;
};

}  // namespace sg::track
