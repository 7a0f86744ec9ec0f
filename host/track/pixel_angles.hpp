// Pixels of the instrument's camera to pointing angles (the IATS paper, sec. 2.4, eqs. 6-8),
// two ways.
//
// The linear model of eqs. 7-8: the angles to add to the telescope's pointing to aim at pixel
// (hpix_g, vpix_g) are
//
//   dHz = i (hpix_g - (hpix_m + k_h))        dV = i (vpix_g - (vpix_m + k_v))
//
// with (hpix_m, vpix_m) the image centre and k_h, k_v the pixel offsets of the line of sight
// caused by the eccentric camera. Units: eq. 6 defines the transfer factor as pixels per angle
// (i = p / alpha), but eqs. 7-8 multiply pixels by it to get angles, so there it must be angle
// per pixel. Here `rad_per_px` is the i of eqs. 7-8 (rad/px) and px_per_rad() the i of eq. 6.
// Signs follow the telescope frame below: x (right in the image) towards increasing Hz, y (down
// in the image) towards increasing V, in both faces.
//
// The exact model: a pinhole camera with OpenCV's distortion (K, D) whose axes are turned by
// R_tel_cam from the telescope frame and whose centre sits at `offset` in it. Telescope frame:
// origin at the intersection of the axes, z along the line of sight, x towards increasing Hz
// (along the trunnion axis), y towards increasing V. A pixel is a ray from the camera centre;
// the point on it at slope distance s from the instrument gives the angles. That distance is
// what the linear model's k_h, k_v stand for: the parallax offset / s (about 10 px at 10 m for
// the TS16's 4.5 cm), so they hold at one distance only.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <optional>

namespace sg::track {

struct PointingOffset {
  double dhz = 0, dv = 0;  // rad, to add to the telescope's Hz and V
};

struct LinearCameraModel {
  double rad_per_px = 0;                                  // i of eqs. 7-8 (rad/px)
  double k_h = 0, k_v = 0;                                // px
  cv::Point2d centre;                                     // (hpix_m, vpix_m), px
  double px_per_rad() const { return 1.0 / rad_per_px; }  // i of eq. 6
};

// Eqs. 7-8.
PointingOffset linear_offset(const LinearCameraModel& m, const cv::Point2d& pixel);
// Their inverse: where a direction dHz, dV away from the line of sight appears.
cv::Point2d linear_pixel(const LinearCameraModel& m, const PointingOffset& o);

struct ExactCameraModel {
  cv::Size image_size;
  cv::Matx33d K = cv::Matx33d::eye();
  cv::Vec<double, 5> D{0, 0, 0, 0, 0};  // k1 k2 p1 p2 k3
  cv::Matx33d R_tel_cam = cv::Matx33d::eye();
  cv::Vec3d offset{0, 0, 0};  // camera centre in the telescope frame (m)
};

// A camera with the given field of view (deg), centred, distortion-free and aligned with the
// telescope (the nominal model of an instrument's data sheet).
ExactCameraModel camera_from_fov(cv::Size size, double fov_h_rad, double fov_v_rad,
                                 const cv::Vec3d& offset);

// The telescope's axes in the instrument frame of eqs. 9-11 at pointing (hz, v): columns x, y, z.
Eigen::Matrix3d telescope_axes(double hz, double v);

// With the telescope at (hz, v): the angles to add to aim at the point seen at `pixel` at
// slope distance s (m) from the instrument (s = 0: at infinity, no parallax), exactly (Hz
// offsets grow as 1 / sin V away from the horizon, which eqs. 7-8 ignore). V stays in face I
// terms (no transit). nullopt when the ray never reaches that distance.
std::optional<PointingOffset> exact_offset(const ExactCameraModel& m, double hz, double v,
                                           const cv::Point2d& pixel, double s);
// Pixel of an instrument-frame point with the telescope at (hz, v) (behind the camera: nullopt).
std::optional<cv::Point2d> exact_pixel(const ExactCameraModel& m, double hz, double v,
                                       const Eigen::Vector3d& point);

// The linear model that agrees with the exact one at slope distance s near the image centre:
// i from the focal lengths' mean, k_h, k_v from where the line of sight's point at s appears.
LinearCameraModel linearise(const ExactCameraModel& m, double s);

}  // namespace sg::track
