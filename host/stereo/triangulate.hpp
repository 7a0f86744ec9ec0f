// Triangulation to 3-D points in the LEFT camera frame (OpenCV axes, metres), with a depth
// uncertainty propagated from the disparity uncertainty: sigma_Z = Z^2 / (f * B) * sigma_d.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "calib/stereo_calibration.hpp"

namespace sg::stereo {

struct Triangulated {
  cv::Point3d p;       // in the left camera frame (m)
  double sigma_z = 0;  // 1-sigma depth uncertainty (m)
  bool valid = false;  // false for disparity <= 0 (point at or behind infinity)
};

// The parallel (rectified) rig of eq. 8 of "Workpiece Recognition and Grasping System Based on
// Binocular Stereo Vision": Z = f B / d, X = B (u - u0) / d, Y = B f (v - v0) / (f d), computed in
// the rectified frame and rotated into the left camera frame by R1^T.
class RectifiedRig {
 public:
  explicit RectifiedRig(const calib::StereoCalibration& calib);
  RectifiedRig(double focal_px, double cx, double cy, double baseline_m);  // R1 = identity

  // (xl, yl) rectified left pixel, disparity d = xl - xr (px), sigma_d its uncertainty (px).
  Triangulated triangulate(double xl, double yl, double disparity, double sigma_d) const;

  // The same point in the RECTIFIED left frame (no rotation; d > 0 is the caller's to check).
  cv::Vec3d triangulate_rectified(double xl, double yl, double disparity) const {
    return {b_ * (xl - cx_) / disparity, b_ * (yl - cy_) / disparity, f_ * b_ / disparity};
  }
  // A point of the rectified left frame -> rectified left pixel, and its disparity (px).
  cv::Point2d project(const cv::Vec3d& X) const {
    return {f_ * X[0] / X[2] + cx_, f_ * X[1] / X[2] + cy_};
  }
  double disparity(double z) const { return f_ * b_ / z; }
  // The ray (z = 1) through a rectified left pixel, in the rectified frame.
  cv::Vec3d ray(cv::Point2d p) const { return {(p.x - cx_) / f_, (p.y - cy_) / f_, 1.0}; }

  double focal() const { return f_; }
  double baseline() const { return b_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  // R1: rotates left-camera coordinates into the rectified frame.
  cv::Matx33d R1() const { return R1t_.t(); }

 private:
  double f_, cx_, cy_, b_;
  cv::Matx33d R1t_ = cv::Matx33d::eye();
};

// General path: raw (distorted) pixel coordinates in both cameras -> cv::triangulatePoints with
// the projections [I|0] and [R|T] on undistorted normalised coordinates. sigma_d (px) is the
// disparity uncertainty used for sigma_z (with f = K1's fx and B = |T|).
std::vector<Triangulated> triangulate_points(const calib::StereoCalibration& calib,
                                             const std::vector<cv::Point2f>& left_raw,
                                             const std::vector<cv::Point2f>& right_raw,
                                             double sigma_d = 0.25);

}  // namespace sg::stereo
