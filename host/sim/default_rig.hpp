// The rig the simulator uses when no calibration file is given: 640x480 cameras, f ~ 620 px,
// 60 mm baseline, moderate barrel distortion and a slightly rotated right camera.
#pragma once

#include "calib/stereo_calibration.hpp"

namespace sg::sim {

calib::StereoCalibration default_rig();

}  // namespace sg::sim
