// Evaluation against a ground-truth homography (Oxford affine benchmark conventions).
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace sg::features {

// Reads a 3x3 homography written as 9 numbers, 3 rows of 3, whitespace separated (the Oxford
// "H1to2p" files). Throws std::runtime_error naming the file and the problem (missing, too few or
// too many numbers, a token that is not a number, a singular matrix).
cv::Matx33d read_homography(const std::string& path);

// Maps a point by H (homogeneous division).
cv::Point2f apply_homography(const cv::Matx33d& H, cv::Point2f p);

struct RepeatabilityCriterion {
  double max_distance_px = 2.5;  // |H x1 - x2| in image 2
  double max_scale_ratio = 1.5;  // sizes agree within this factor after H's local scale change
};

struct Repeatability {
  int common1 = 0;           // keypoints of image 1 whose H-image falls inside image 2
  int common2 = 0;           // keypoints of image 2 whose H^-1-image falls inside image 1
  int correspondences = 0;   // one-to-one pairs meeting the criterion
  double repeatability = 0;  // correspondences / min(common1, common2)
};

// Repeatability by the simple criterion: a pair (k1, k2) corresponds when k2 lies within
// max_distance_px of H k1 and k2.size / (k1.size * sqrt|det J_H(k1)|) is within max_scale_ratio
// of 1. Pairs are assigned one-to-one, nearest first.
Repeatability repeatability(const std::vector<cv::KeyPoint>& k1,
                            const std::vector<cv::KeyPoint>& k2, const cv::Matx33d& H,
                            cv::Size image1, cv::Size image2,
                            const RepeatabilityCriterion& criterion = {});

// Matches whose image-1 keypoint maps by H to within max_error_px of its image-2 keypoint.
// With `mask` (same length as matches), only matches with mask[i] != 0 are counted.
int count_correct_matches(const std::vector<cv::KeyPoint>& k1, const std::vector<cv::KeyPoint>& k2,
                          const std::vector<cv::DMatch>& matches, const cv::Matx33d& H,
                          double max_error_px = 3.0,
                          const std::vector<unsigned char>* mask = nullptr);

// Side-by-side drawing of the matches before (top) and after (bottom, inliers only) filtering.
cv::Mat draw_match_panels(const cv::Mat& image1, const std::vector<cv::KeyPoint>& k1,
                          const cv::Mat& image2, const std::vector<cv::KeyPoint>& k2,
                          const std::vector<cv::DMatch>& matches,
                          const std::vector<unsigned char>& inlier);

}  // namespace sg::features
