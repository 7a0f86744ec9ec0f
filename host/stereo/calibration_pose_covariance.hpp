// What the calibration's own uncertainty (StereoCalibration::parameter_covariance) adds to the
// pose of a rigid body located by triangulation: the body's points seen in both raw images are
// triangulated again with each parameter moved by its 1-sigma, the rigid motion that best maps
// the old points onto the new ones is the pose's response (a numerical Jacobian, forward
// differences), and cov = J Sigma_calib J^T.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "calib/stereo_calibration.hpp"

namespace sg::stereo {

// Covariance (6x6) of the perturbation (w, v) of a pose in the LEFT camera frame, X -> X + w x X
// + v (w rotation vector in rad, v in m), caused by the calibration's parameter uncertainty, for
// a body whose points `points_cam` (left camera frame, m, at least 3 not on one line) were
// triangulated. Zero when the calibration carries no parameter covariance.
cv::Matx66d calibration_pose_covariance(const calib::StereoCalibration& calib,
                                        const std::vector<cv::Vec3d>& points_cam);

// Covariance (3x3) of the point `p` (same frame) carried by a pose perturbation (w, v) with
// covariance `C` (as above): p moves by w x p + v = -[p]x w + v.
cv::Matx33d point_covariance(const cv::Matx66d& C, const cv::Vec3d& p);

// Midpoint triangulation of raw (distorted) pixels, double precision, in the left camera frame.
cv::Vec3d triangulate_raw(const calib::StereoCalibration& calib, const cv::Point2d& left,
                          const cv::Point2d& right);

}  // namespace sg::stereo
