// A calibrated stereo rig: both cameras' intrinsics and distortion, the pose of the right camera
// relative to the left, and the rectification that makes epipolar lines horizontal.
//
// Conventions (OpenCV): a point X_l in the left camera frame is X_r = R * X_l + T in the right
// camera frame; T is in metres. Distortion follows OpenCV's model (k1 k2 p1 p2 [k3 ...]).
// Rectification: R1/R2 rotate each camera into the common rectified frame, P1/P2 are the 3x4
// rectified projections (P2(0,3) = -f * B), Q reprojects (x, y, d, 1) to 3-D.
//
// Stored as human-readable YAML through cv::FileStorage:
//   image_width, image_height, K1, D1, K2, D2, R, T, E, F, R1, R2, P1, P2, Q,
//   rms_left, rms_right, rms_stereo, per_view_errors (Nx3: left, right, stereo), board,
//   parameter_covariance (NxN, calibration_parameters.hpp order), parameter_names.
// A file without parameter_covariance (written before it existed, or by hand) loads with it
// empty: the calibration's uncertainty is then unknown and locate's sigma covers the image
// measurements only.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace sg::calib {

struct StereoCalibration {
  cv::Size image_size;
  cv::Mat K1, D1;             // left intrinsics (3x3 CV_64F), distortion (1xN CV_64F)
  cv::Mat K2, D2;             // right
  cv::Mat R, T;               // right-from-left: X_r = R * X_l + T (3x3, 3x1, metres)
  cv::Mat E, F;               // essential and fundamental matrices (raw pixel coordinates)
  cv::Mat R1, R2, P1, P2, Q;  // rectification (see header comment)
  double rms_left = 0, rms_right = 0, rms_stereo = 0;  // reprojection RMS (px), 0 if unknown
  cv::Mat per_view_errors;  // Nx3 CV_64F (left, right, stereo RMS per view), may be empty
  std::string board;        // description of the board used, e.g. "chessboard 9x6 25mm"
  // Covariance of the parameters (calibration_parameters.hpp order: fx1 fy1 cx1 cy1 D1 fx2 fy2
  // cx2 cy2 D2 rvec T), from the board corners (calibration_covariance.hpp); empty: unknown.
  cv::Mat parameter_covariance;

  // Rectified focal length (px) and baseline (m, > 0) read from P1/P2.
  double rectified_focal() const;
  double baseline() const;
  bool has_rectification() const { return !P1.empty() && !P2.empty(); }
};

// Fills R1, R2, P1, P2, Q with cv::stereoRectify (CALIB_ZERO_DISPARITY, given alpha: 0 keeps
// only valid pixels, 1 keeps all source pixels, -1 OpenCV's default).
void compute_rectification(StereoCalibration& calib, double alpha = 0.0);

// Builds a calibration from given intrinsics and pose (E and F derived, rectification computed).
StereoCalibration make_stereo_calibration(cv::Size image_size, const cv::Mat& K1, const cv::Mat& D1,
                                          const cv::Mat& K2, const cv::Mat& D2, const cv::Mat& R,
                                          const cv::Mat& T);

// Reads a calibration YAML. Throws std::runtime_error naming the file and the missing or bad key.
// A file without rectification gets one computed (alpha 0).
StereoCalibration load_stereo_calibration(const std::string& path);

// Writes the calibration YAML. Throws std::runtime_error when the file cannot be written.
void save_stereo_calibration(const std::string& path, const StereoCalibration& calib);

// Writes the calibration keys into an open FileStorage (for files that hold more than it).
void write_stereo_calibration(cv::FileStorage& fs, const StereoCalibration& calib);

}  // namespace sg::calib
