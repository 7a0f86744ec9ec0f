// Human-readable views of a CalibrationReport: the per-view error table and its plot ("Workpiece
// Recognition and Grasping System Based on Binocular Stereo Vision", figure 5: per-view RMS of each
// camera and of the pair).
#pragma once

#include <opencv2/core.hpp>

#include <string>

#include "calib/calibrate_stereo.hpp"

namespace sg::calib {

// One line per view: names, status, left / right / stereo RMS (px); then the totals.
std::string format_view_table(const CalibrationReport& report);

// Bar chart (BGR image): per used view the left, right and stereo RMS, with the 0.5 px target.
cv::Mat plot_view_errors(const CalibrationReport& report);

}  // namespace sg::calib
