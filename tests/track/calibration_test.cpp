// Calibration of the camera models from rotations, on generated data with known truth: pixels
// made by the linear model with known i, k_h, k_v (and noise) give them back; pixels made by an
// exact camera (misaligned, distorted, eccentric) give back its focal lengths and rotation, and
// a linear model whose k_v is the parallax at the target's distance.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <numbers>

#include "station/polar.hpp"
#include "track/camera_calibration.hpp"

namespace st = sg::track;
constexpr double kDeg = std::numbers::pi / 180;

namespace {

template <class PixelOf>
st::RotationSamples grid_samples(PixelOf pixel_of, double noise_px, unsigned seed) {
  st::RotationSamples s;
  s.hz0 = 6.0864;
  s.v0 = 1.7135;
  s.s0 = 10.2;
  s.image_size = {640, 480};
  cv::RNG rng(seed);
  for (int a = -3; a <= 3; ++a)
    for (int b = -2; b <= 2; ++b) {
      st::RotationSample r;
      r.hz = s.hz0 + a * 1.1 * kDeg;  // +-3.3 deg, +-2 deg: the view's middle two thirds
      r.v = s.v0 + b * 1.0 * kDeg;
      r.pixel =
          pixel_of(s, r.hz, r.v) + cv::Point2d(rng.gaussian(noise_px), rng.gaussian(noise_px));
      s.samples.push_back(r);
    }
  return s;
}

}  // namespace

TEST(Calibration, LinearModelRecoversKnownIAndCorrections) {
  st::LinearCameraModel truth;
  truth.rad_per_px = 4.3e-4;
  truth.centre = {319.5, 239.5};
  truth.k_h = 2.5;
  truth.k_v = 10.4;
  const auto s = grid_samples(
      [&](const st::RotationSamples& g, double hz, double v) {
        return st::linear_pixel(truth, {g.hz0 - hz, g.v0 - v});
      },
      0.1, 7);
  const st::LinearFit f = st::fit_linear(s, truth.centre);
  EXPECT_NEAR(f.model.rad_per_px, truth.rad_per_px, 1e-3 * truth.rad_per_px);
  EXPECT_NEAR(f.model.k_h, truth.k_h, 0.1);
  EXPECT_NEAR(f.model.k_v, truth.k_v, 0.1);
  EXPECT_NEAR(f.model.px_per_rad(), 1 / truth.rad_per_px, 2e-3 / truth.rad_per_px);
  EXPECT_GT(f.rms_px, 0.05);
  EXPECT_LT(f.rms_px, 0.2);
  EXPECT_GT(f.sigma_k_v, 0);
  EXPECT_LT(f.sigma_k_v, 0.1);
  // Each estimate within 4 of its standard deviations.
  EXPECT_LT(std::abs(f.model.k_h - truth.k_h), 4 * f.sigma_k_h);
  EXPECT_LT(std::abs(f.model.rad_per_px - truth.rad_per_px), 4 * f.sigma_rad_per_px);
}

TEST(Calibration, ExactModelRecoversFocalLengthsRotationAndDistortion) {
  st::ExactCameraModel truth =
      st::camera_from_fov({640, 480}, 15.5 * kDeg, 11.7 * kDeg, {0, -0.045, 0});
  truth.K(0, 0) *= 1.02;
  truth.K(1, 1) *= 0.99;
  truth.D[0] = -0.3;
  cv::Rodrigues(cv::Vec3d(2e-3, -1.5e-3, 4e-3), truth.R_tel_cam);
  auto pixel_of = [&](const st::RotationSamples& g, double hz, double v) {
    return *st::exact_pixel(truth, hz, v, sg::station::polar_to_local(g.hz0, g.v0, g.s0));
  };
  const auto s = grid_samples(pixel_of, 0.05, 3);
  const st::ExactCameraModel nominal =
      st::camera_from_fov({640, 480}, 15.5 * kDeg, 11.7 * kDeg, {0, -0.045, 0});
  const st::ExactFit f = st::fit_exact(s, nominal);
  EXPECT_NEAR(f.model.K(0, 0), truth.K(0, 0), 1.0);
  EXPECT_NEAR(f.model.K(1, 1), truth.K(1, 1), 1.0);
  cv::Vec3d r, rt;
  cv::Rodrigues(f.model.R_tel_cam, r);
  cv::Rodrigues(truth.R_tel_cam, rt);
  EXPECT_LT(cv::norm(r - rt), 2e-5);
  EXPECT_NEAR(f.model.D[0], truth.D[0], 0.05);
  EXPECT_LT(std::abs(f.model.D[0] - truth.D[0]), 4 * f.sigma_k1);
  EXPECT_LT(std::abs(f.model.K(0, 0) - truth.K(0, 0)), 4 * f.sigma_fx);
  EXPECT_LT(f.rms_px, 0.1);

  // The linear model fitted to the same pixels: k_v is the parallax at 10.2 m plus the pitch.
  const st::LinearFit lin = st::fit_linear(s, {319.5, 239.5});
  const st::LinearCameraModel at_s0 = st::linearise(truth, s.s0);
  EXPECT_NEAR(lin.model.k_v, at_s0.k_v, 1.0);
  EXPECT_NEAR(lin.model.k_h, at_s0.k_h, 1.0);
  EXPECT_NEAR(lin.model.rad_per_px, at_s0.rad_per_px, 0.03 * at_s0.rad_per_px);
  // ... but it cannot follow the distortion: its residuals are larger than the exact model's.
  EXPECT_GT(lin.rms_px, 3 * f.rms_px);
  EXPECT_THROW(st::fit_linear(st::RotationSamples{}, {0, 0}), std::invalid_argument);
}
