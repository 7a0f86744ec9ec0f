// Which simulated oblique views a workpiece model needs, from the cell's geometry.
//
// A model holds the face as seen straight on and as warped to a few view tilts (ModelSpec::
// tilts_deg). Descriptors tolerate a compression of about 1.7x between the view they were made
// on and the view they are matched in, so the tilts a model needs follow from the steepest view
// the cell's camera has of the face within the working range: a camera looking down at 30 deg
// from the vertical sees a part lying on the table at most ~60 deg off its normal across a 60 deg
// field; one at 70 deg would see the table up to the horizon, but only as far as the depth
// range reaches (0.5 m above the table and 1.2 m deep, a 600 px lens on 640 x 480: 67 deg).
#pragma once
#include <opencv2/core.hpp>
#include <opencv2/core/affine.hpp>

#include <vector>

#include "calib/stereo_calibration.hpp"

namespace sg::locate {

// The largest angle (deg, 0-90) between the left camera's line of sight and the normal of a face
// parallel to the robot base's XY plane (the top of a part lying on the table the arm stands
// on), over the left image (border and interior sampled every 1/16 of the image, distortion
// removed), where the line of sight meets that plane at a depth (camera z) of at most
// `max_depth_m` (LocateOptions::z_max: nothing farther is located). `T_base_cam` is the left
// camera's pose in the base frame (the hand-eye file's). Throws std::invalid_argument when the
// camera is not above the plane or no line of sight meets it within the depth.
double max_view_angle_deg(const calib::StereoCalibration& rig, const cv::Affine3d& T_base_cam,
                          double max_depth_m);

// The simulated view tilts (deg) for faces seen up to `max_view_deg` off their normal: from the
// ladder 35, 55, 70, 78 (compressions 1.22, 1.74, 2.92, 4.8; neighbours within 1.7x) every tilt
// until one at or beyond `max_view_deg` (60 -> 35 55 70; 50 -> 35 55; above 70 -> all four).
// Nothing steeper: a face compressed more than ~5x leaves too few keypoints to find it by (and
// its view would need 17 directions). Throws std::invalid_argument outside [0, 90].
std::vector<double> tilts_for_view_angle(double max_view_deg);

// Whether a model's simulated view tilts reach a cell's steepest view of the face: its largest
// tilt is at least the last one tilts_for_view_angle(max_view_deg) picks, less 5 deg (a model
// taught with tilts of its own choice). A model with no tilts covers nothing.
bool views_cover(const std::vector<double>& tilts_deg, double max_view_deg);

}  // namespace sg::locate
