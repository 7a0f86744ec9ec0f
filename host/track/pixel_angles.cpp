#include "track/pixel_angles.hpp"

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <numbers>

#include "station/polar.hpp"

namespace sg::track {

namespace {
constexpr double kPi = std::numbers::pi;
}  // namespace

PointingOffset linear_offset(const LinearCameraModel& m, const cv::Point2d& p) {
  return {m.rad_per_px * (p.x - (m.centre.x + m.k_h)), m.rad_per_px * (p.y - (m.centre.y + m.k_v))};
}

cv::Point2d linear_pixel(const LinearCameraModel& m, const PointingOffset& o) {
  return {o.dhz / m.rad_per_px + m.centre.x + m.k_h, o.dv / m.rad_per_px + m.centre.y + m.k_v};
}

ExactCameraModel camera_from_fov(cv::Size size, double fov_h, double fov_v,
                                 const cv::Vec3d& offset) {
  ExactCameraModel m;
  m.image_size = size;
  const double fx = 0.5 * size.width / std::tan(0.5 * fov_h);
  const double fy = 0.5 * size.height / std::tan(0.5 * fov_v);
  m.K = cv::Matx33d(fx, 0, 0.5 * (size.width - 1), 0, fy, 0.5 * (size.height - 1), 0, 0, 1);
  m.offset = offset;
  return m;
}

Eigen::Matrix3d telescope_axes(double hz, double v) {
  const double sh = std::sin(hz), ch = std::cos(hz), sv = std::sin(v), cv_ = std::cos(v);
  Eigen::Matrix3d R;
  R.col(0) << -sh, ch, 0.0;             // towards increasing Hz
  R.col(1) << ch * cv_, sh * cv_, -sv;  // towards increasing V
  R.col(2) << ch * sv, sh * sv, cv_;    // the line of sight
  return R;
}

namespace {

Eigen::Vector3d to_eigen(const cv::Vec3d& v) {
  return {v[0], v[1], v[2]};
}

Eigen::Matrix3d to_eigen(const cv::Matx33d& m) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m(i, j);
  return r;
}

}  // namespace

std::optional<PointingOffset> exact_offset(const ExactCameraModel& m, double hz, double v,
                                           const cv::Point2d& pixel, double s) {
  std::vector<cv::Point2d> in{pixel}, out;
  cv::undistortPoints(in, out, cv::Mat(m.K), cv::Mat(m.D), cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-14));
  const Eigen::Vector3d d =
      (to_eigen(m.R_tel_cam) * Eigen::Vector3d(out[0].x, out[0].y, 1.0)).normalized();
  Eigen::Vector3d p;  // telescope frame
  if (s <= 0) {
    p = d;
  } else {
    // |c + l d| = s, l > 0.
    const Eigen::Vector3d c = to_eigen(m.offset);
    const double b = c.dot(d), disc = b * b - (c.squaredNorm() - s * s);
    if (disc < 0) return std::nullopt;
    const double l = -b + std::sqrt(disc);
    if (l <= 0) return std::nullopt;
    p = c + l * d;
  }
  // The point's angles in the instrument frame, relative to the pointing (Hz wrapped).
  const station::Polar pol = station::local_to_polar(telescope_axes(hz, v) * p);
  double dhz = pol.hz - hz;
  while (dhz > kPi) dhz -= 2 * kPi;
  while (dhz < -kPi) dhz += 2 * kPi;
  return PointingOffset{dhz, pol.v - v};
}

std::optional<cv::Point2d> exact_pixel(const ExactCameraModel& m, double hz, double v,
                                       const Eigen::Vector3d& point) {
  const Eigen::Vector3d p_tel = telescope_axes(hz, v).transpose() * point;
  const Eigen::Vector3d p_cam = to_eigen(m.R_tel_cam).transpose() * (p_tel - to_eigen(m.offset));
  if (p_cam.z() <= 0) return std::nullopt;
  std::vector<cv::Point3d> obj{{p_cam.x(), p_cam.y(), p_cam.z()}};
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(m.K), cv::Mat(m.D), img);
  return img[0];
}

LinearCameraModel linearise(const ExactCameraModel& m, double s) {
  LinearCameraModel l;
  l.rad_per_px = 2.0 / (m.K(0, 0) + m.K(1, 1));
  l.centre = {0.5 * (m.image_size.width - 1), 0.5 * (m.image_size.height - 1)};
  const auto px = exact_pixel(m, 0.0, kPi / 2, station::polar_to_local(0.0, kPi / 2, s));
  if (px) {
    l.k_h = px->x - l.centre.x;
    l.k_v = px->y - l.centre.y;
  }
  return l;
}

}  // namespace sg::track
