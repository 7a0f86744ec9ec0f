// The hand-eye file: the camera's pose in the robot base frame, T_base_cam (maps left-camera
// coordinates, OpenCV axes, metres, to robot-base coordinates, z up). `stereograsp handeye`
// writes it; `stereograsp locate`, `stereograsp run` and the demo read it.
//
// YAML (cv::FileStorage), every key checked on reading:
//   T_base_cam       4x4, rotation orthonormal within 1e-6, last row 0 0 0 1     (required)
//   T_gripper_board  4x4 rigid motion: the board's mount on the gripper            (optional)
//   method           string: the solver or how the pose was obtained             (optional)
//   rms_mm, rms_deg  numbers >= 0: the residual of the calibration               (optional)
//   methods          list of {method, ok, rms_mm, rms_deg}: every solver tried   (optional)
// A file of an earlier release with `rms_position` (metres) reads as rms_mm = 1000 x it.
#pragma once

#include <opencv2/core/affine.hpp>

#include <optional>
#include <string>
#include <vector>

namespace sg::calib {

struct HandEyeMethodResidual {
  std::string method;
  bool ok = false;
  double rms_mm = 0, rms_deg = 0;
};

struct HandEyeFile {
  cv::Affine3d T_base_cam = cv::Affine3d::Identity();
  std::optional<cv::Affine3d> T_gripper_board;
  std::string method;
  double rms_mm = 0, rms_deg = 0;  // 0 when unknown
  std::vector<HandEyeMethodResidual> methods;
};

// Throws std::runtime_error "hand-eye file PATH: KEY: what is wrong" (missing, unreadable,
// not 4x4, not a rigid motion, not a number, negative).
HandEyeFile load_hand_eye(const std::string& path);
// Throws std::runtime_error naming the file when it cannot be written.
void save_hand_eye(const std::string& path, const HandEyeFile& he);

}  // namespace sg::calib
