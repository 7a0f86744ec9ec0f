// What an estimated stereo calibration costs in 3-D position against the rig it was estimated
// for: points seen through the true rig (raw pixels in both cameras) are triangulated with the
// estimate, and the error is split by parameter group (the estimate's value of one group, the
// truth's for the rest).
#pragma once

#include <string>
#include <vector>

#include "calib/stereo_calibration.hpp"

namespace sg::sim {

// RMS 3-D position error (m) over a grid of points at depth z (left camera frame) that both
// cameras see: each point projected through `truth` and triangulated with `estimate`.
double calibration_position_error(const calib::StereoCalibration& estimate,
                                  const calib::StereoCalibration& truth, double z);

struct CalibrationErrorPart {
  std::string group;            // "fx fy (left)", "baseline length", ...
  std::string difference;       // estimate - truth, in the group's units
  std::vector<double> error_m;  // calibration_position_error at each depth
};

// One entry per parameter group, then "all" (the whole estimate), at each of `depths` (m).
std::vector<CalibrationErrorPart> calibration_error_parts(const calib::StereoCalibration& estimate,
                                                          const calib::StereoCalibration& truth,
                                                          const std::vector<double>& depths);

}  // namespace sg::sim
