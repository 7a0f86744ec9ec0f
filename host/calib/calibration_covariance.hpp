// The covariance of a stereo calibration's parameters (calibration_parameters.hpp order) from
// the board corners it was estimated from: Gauss-Newton on every reprojection residual of both
// cameras, the calibration's parameters and each view's board pose in the left camera together
// (the board poses eliminated by their Schur complement), cov = s^2 (J^T J)^-1 with s^2 the
// residuals' variance. The parameters `camera_flags` fix get zero variance.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "calib/stereo_calibration.hpp"

namespace sg::calib {

struct StereoBoardView {
  std::vector<cv::Point3f> object;       // board corners seen by both cameras (board frame, m)
  std::vector<cv::Point2f> left, right;  // their raw pixels, same order
};

// parameter_count x parameter_count, CV_64F. Throws std::invalid_argument with fewer than 3
// views or a view whose three lists differ in length.
cv::Mat calibration_covariance(const StereoCalibration& calib,
                               const std::vector<StereoBoardView>& views, int camera_flags);

}  // namespace sg::calib
