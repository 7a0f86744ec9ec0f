// The calibration report of the web view (GET /api/calibration, drawn by /calibration): what
// the stereo calibration file holds (calib/stereo_calibration.hpp), as JSON.
//
//   {"file", "board", "image_size": [w, h], "rms_left", "rms_right", "rms_stereo" (px),
//    "baseline_m", "focal_px", "K1", "D1", "K2", "D2", "R", "T" (row-major arrays of rows),
//    "per_view_errors": [[left, right, stereo], ...] (px, one row per view used; may be empty)}
// A file that cannot be read gives {"file", "error"}.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "calib/stereo_calibration.hpp"

namespace sg::web {

nlohmann::json calibration_json(const calib::StereoCalibration& c, const std::string& file);
nlohmann::json load_calibration_json(const std::string& file);  // never throws

}  // namespace sg::web
