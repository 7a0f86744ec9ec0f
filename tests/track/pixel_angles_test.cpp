// Pixels to angles: eqs. 7-8 and their inverse, the exact model's round trip through a
// projection, the parallax the linear k_v stands for, and the units of i.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <numbers>

#include "station/polar.hpp"
#include "track/pixel_angles.hpp"

namespace st = sg::track;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

TEST(PixelAngles, LinearEq7And8WithAnglePerPixel) {
  st::LinearCameraModel m;
  m.rad_per_px = 4.25e-4;
  m.centre = {319.5, 239.5};
  m.k_h = -1.5;
  m.k_v = 10.5;
  EXPECT_NEAR(m.px_per_rad(), 1 / 4.25e-4, 1e-9);  // eq. 6's i: pixels per angle
  // The pixel where the line of sight appears gives no offset.
  const st::PointingOffset z = st::linear_offset(m, {318.0, 250.0});
  EXPECT_NEAR(z.dhz, 0, 1e-15);
  EXPECT_NEAR(z.dv, 0, 1e-15);
  // 100 px right and 20 px down of it: turn right (Hz grows) and down (V grows).
  const st::PointingOffset o = st::linear_offset(m, {418.0, 270.0});
  EXPECT_NEAR(o.dhz, 100 * 4.25e-4, 1e-12);
  EXPECT_NEAR(o.dv, 20 * 4.25e-4, 1e-12);
  const cv::Point2d back = st::linear_pixel(m, o);
  EXPECT_NEAR(back.x, 418.0, 1e-9);
  EXPECT_NEAR(back.y, 270.0, 1e-9);
}

TEST(PixelAngles, ExactModelRoundTripAndParallax) {
  st::ExactCameraModel m =
      st::camera_from_fov({640, 480}, 15.5 * kDeg, 11.7 * kDeg, {0, -0.045, 0});
  m.D[0] = -0.05;
  cv::Rodrigues(cv::Vec3d(1e-3, -2e-3, 5e-4), m.R_tel_cam);
  const double hz = 6.0864, v = 1.7135;
  for (const double s : {5.0, 10.0, 20.0}) {
    // A point 1.2 deg right and 0.8 deg below the line of sight at distance s.
    const Eigen::Vector3d P = sg::station::polar_to_local(hz + 1.2 * kDeg, v + 0.8 * kDeg, s);
    const auto px = st::exact_pixel(m, hz, v, P);
    ASSERT_TRUE(px);
    const auto o = st::exact_offset(m, hz, v, *px, s);
    ASSERT_TRUE(o);
    EXPECT_NEAR(o->dhz, 1.2 * kDeg, 1e-9) << s;
    EXPECT_NEAR(o->dv, 0.8 * kDeg, 1e-9) << s;
  }
  // The line of sight's point at s appears offset / s * f below the centre (camera above it).
  const st::ExactCameraModel n =
      st::camera_from_fov({640, 480}, 15.5 * kDeg, 11.7 * kDeg, {0, -0.045, 0});
  const double fy = n.K(1, 1);
  for (const double s : {5.0, 10.0, 20.0}) {
    const st::LinearCameraModel l = st::linearise(n, s);
    EXPECT_NEAR(l.k_v, fy * 0.045 / s, 1e-3 * fy * 0.045 / s) << s;
    EXPECT_NEAR(l.k_h, 0.0, 1e-9);
    EXPECT_NEAR(l.rad_per_px, 2 / (n.K(0, 0) + fy), 1e-15);
  }
  // Behind the camera: no pixel.
  EXPECT_FALSE(st::exact_pixel(n, hz, v, sg::station::polar_to_local(hz + kPi, v, 10)));
}
