// Stereo calibration that checks itself ("Workpiece Recognition and Grasping System Based on
// Binocular Stereo Vision", sec. 3.1 and 4.1): Zhang's method per camera (cv::calibrateCamera) and
// for the pair (cv::stereoCalibrate, Levenberg-Marquardt), with
//   - per-view RMS for each camera and for the pair,
//   - detection and repair (or rejection) of views whose right corner order is turned by 180 deg
//     relative to the left (a symmetric chessboard seen upside down by one camera),
//   - outlier views flagged (and removed with drop_outliers, then everything redone),
//   - warnings for poor image coverage and too little tilt diversity,
//   - rectification (cv::stereoRectify),
//   - the covariance of the parameters (calibration_covariance.hpp), kept in the calibration.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "calib/board.hpp"
#include "calib/stereo_calibration.hpp"

namespace sg::calib {

struct CalibrateOptions {
  Board board;
  DetectOptions detect;
  int camera_flags = 0;  // cv::calibrateCamera flags for each camera
  // stereoCalibrate refines both cameras' intrinsics with R, T (CALIB_USE_INTRINSIC_GUESS +
  // camera_flags) instead of keeping each camera's own (CALIB_FIX_INTRINSIC): on generated views
  // this cut the position error the calibration causes at 0.8 m about 4x (docs/calibration.md).
  bool refine_intrinsics = true;
  bool drop_outliers = false;        // remove flagged views and calibrate again
  double outlier_factor = 3.0;       // flagged: stereo RMS > median + factor * 1.4826 * MAD,
  double outlier_min_excess = 0.15;  // and > 2x median, and > median + this (px)
  double rectify_alpha = 0.0;        // cv::stereoRectify alpha
  double min_coverage = 0.6;         // warn below this fraction of the image covered by boards
  double min_tilt_spread_deg = 20;   // warn when board normals span less than this
  std::function<void(const std::string&)> progress;  // one line per step, may be empty
};

struct ViewReport {
  std::string left, right;  // image names
  bool used = false;
  std::string status;  // "ok", "no board in left", "flipped, repaired", "outlier, dropped", ...
  bool outlier = false;
  double rms_left = 0, rms_right = 0, rms_stereo = 0;  // px, 0 when not used
};

struct CalibrationReport {
  StereoCalibration calib;
  std::vector<ViewReport> views;
  int views_used = 0, views_rejected = 0;
  double coverage_left = 0, coverage_right = 0;  // fraction of the image covered by boards
  double tilt_spread_deg = 0;                    // largest angle between two board normals
  std::vector<std::string> warnings;
};

// Calibrates from image pairs (8-bit grey or BGR; names are used in messages). Throws
// std::runtime_error with one line naming what and where: unequal counts, a size mismatch, no
// board found in any view, fewer than 3 usable views.
CalibrationReport calibrate_stereo(const std::vector<cv::Mat>& left,
                                   const std::vector<cv::Mat>& right,
                                   const std::vector<std::string>& left_names,
                                   const std::vector<std::string>& right_names,
                                   const CalibrateOptions& options);

// The same from image files (an unreadable file is an error naming it).
CalibrationReport calibrate_stereo_files(const std::vector<std::string>& left_files,
                                         const std::vector<std::string>& right_files,
                                         const CalibrateOptions& options);

// Single camera, as OpenCV's published recipe: detect in every image, cv::calibrateCamera.
// Returns the RMS; fills K, D and per-view errors when given.
double calibrate_camera(const std::vector<cv::Mat>& images, const CalibrateOptions& options,
                        cv::Mat* K = nullptr, cv::Mat* D = nullptr,
                        std::vector<double>* per_view = nullptr);

}  // namespace sg::calib
