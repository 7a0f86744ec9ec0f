// Robust geometric models between matched points: MSAC scoring through OpenCV's USAC framework,
// then a least-squares refinement on the inliers.
//
//   homography: x2 ~ H x1 (8 dof, planar scene or pure rotation)
//   affine:     x2 = A x1 + t (6 dof, eq. 5 of Schwieger, Lerke, Kerekes, "Image-based Target
//   Detection and Tracking Using Image-assisted Robotic Total Stations")
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace sg::features {

enum class Model { homography, affine };

struct RobustOptions {
  double threshold_px = 3.0;  // inlier reprojection error in image 2
  double confidence = 0.999;
  int max_iterations = 5000;
  int seed = 0;  // random generator state: the same input gives the same answer
};

struct ModelFit {
  bool ok = false;  // false: too few points or no consensus
  cv::Matx33d H =
      cv::Matx33d::eye();  // maps image-1 pixels to image-2 pixels (affine: last row 0 0 1)
  std::vector<std::uint8_t> inlier;  // per match, 1 for an inlier
  int inliers = 0;
};

// Fits the model to p1[i] -> p2[i]. Needs at least 4 (homography) or 3 (affine) pairs.
ModelFit fit_model(const std::vector<cv::Point2f>& p1, const std::vector<cv::Point2f>& p2,
                   Model model, const RobustOptions& options = {});

// Least-squares fit to all given pairs (used for the refinement; exposed for tests).
bool fit_least_squares(const std::vector<cv::Point2f>& p1, const std::vector<cv::Point2f>& p2,
                       Model model, cv::Matx33d& H);

// Image-2 reprojection error of each pair under H.
std::vector<double> transfer_errors(const std::vector<cv::Point2f>& p1,
                                    const std::vector<cv::Point2f>& p2, const cv::Matx33d& H);

}  // namespace sg::features
