// The camera's pose in the robot base frame (the result of a hand-eye calibration), T_base_cam:
// maps left-camera coordinates (OpenCV axes, metres) to robot-base coordinates (z up).
//
// YAML (cv::FileStorage): T_base_cam: 4x4 matrix (rotation orthonormal within 1e-6, last row
// 0 0 0 1), optionally `rms_position` (m) and `method` (a note on how it was obtained).
#pragma once

#include <opencv2/core/affine.hpp>

#include <string>

namespace sg::target {

struct HandEye {
  cv::Affine3d T_base_cam = cv::Affine3d::Identity();
  double rms_position = 0;  // m, 0 if unknown
  std::string method;
};

// Throws std::runtime_error naming the file and the bad key (missing, not 4x4, not a rigid motion).
HandEye load_hand_eye(const std::string& path);
void save_hand_eye(const std::string& path, const HandEye& he);

}  // namespace sg::target
