// A stereo calibration as one parameter vector, the order of
// StereoCalibration::parameter_covariance:
//   fx1 fy1 cx1 cy1 D1[0 .. n1)  fx2 fy2 cx2 cy2 D2[0 .. n2)  rvec(R)[3]  T[3]
// (n1, n2: the distortion coefficients the calibration has, 5 for k1 k2 p1 p2 k3; rvec the
// Rodrigues vector of R; T in metres).
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "calib/stereo_calibration.hpp"

namespace sg::calib {

int parameter_count(const StereoCalibration& calib);

// Names in the order above ("fx1", ..., "D1[0]", ..., "rx", ..., "tz").
std::vector<std::string> parameter_names(const StereoCalibration& calib);

// The parameter vector (parameter_count x 1, CV_64F).
cv::Mat calibration_parameters(const StereoCalibration& calib);

// A copy of `calib` with K1, D1, K2, D2, R, T set from `p` (E, F and the rectification are NOT
// recomputed). Throws std::invalid_argument when p has the wrong size.
StereoCalibration with_parameters(const StereoCalibration& calib, const cv::Mat& p);

// Which parameters cv::calibrateCamera's `camera_flags` leave free (1) or fix (0), same order.
std::vector<int> free_parameters(const StereoCalibration& calib, int camera_flags);

}  // namespace sg::calib
