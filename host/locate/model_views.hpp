// Which simulated oblique views a workpiece model needs, from the cell's geometry.
//
// A model holds the face as seen straight on and as warped to a few view tilts (ModelSpec::
// tilts_deg). Descriptors tolerate a compression of about 1.7x between the view they were made
// on and the view they are matched in, so the tilts a model needs follow from the steepest view
// the cell's camera has of the face: a camera looking down at 30 deg from the vertical sees a
// part lying on the table at most ~60 deg off its normal across a 60 deg field, one at 70 deg
// up to ~100 (the far edge, beyond the horizon, where no part is).
#pragma once
#include <opencv2/core.hpp>

#include <vector>

#include "calib/stereo_calibration.hpp"

namespace sg::locate {

// The largest angle (deg, 0-90) between the left camera's line of sight and the normal of a face
// parallel to the robot base's XY plane (the top of a part lying on the table the arm stands
// on), over the left image (border and interior sampled every 1/16 of the image, distortion
// removed). `R_base_cam` is the camera's orientation in the base frame (the hand-eye's
// T_base_cam.rotation()). Lines of sight above the base's horizon, which meet no table, are
// left out; throws std::invalid_argument when no line of sight meets the table.
double max_view_angle_deg(const calib::StereoCalibration& rig, const cv::Matx33d& R_base_cam);

// The simulated view tilts (deg) for faces seen up to `max_view_deg` off their normal: from the
// ladder 35, 55, 70, 78 (compressions 1.22, 1.74, 2.92, 4.8; neighbours within 1.7x) every tilt
// until one at or beyond `max_view_deg` (60 -> 35 55 70; 50 -> 35 55; above 70 -> all four).
// Nothing steeper: a face compressed more than ~5x leaves too few keypoints to find it by (and
// its view would need 17 directions). Throws std::invalid_argument outside [0, 90].
std::vector<double> tilts_for_view_angle(double max_view_deg);

}  // namespace sg::locate
