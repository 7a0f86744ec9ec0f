// The accuracy benchmark's hand-eye (tools/locate-accuracy/generated_hand_eye.hpp): the board on
// the arm rendered by the simulator, its poses through `stereograsp handeye`'s code. With the true
// rig it lands within a fraction of a millimetre of the truth; with a focal length 1 % off (a bad
// calibration) it does not, so the bound sees an error of that size.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "generated_hand_eye.hpp"
#include "sim/default_rig.hpp"
#include "sim/renderer.hpp"

namespace {

sg::tools::GeneratedHandEye solve(const sg::calib::StereoCalibration& locators, uint64_t seed) {
  const auto rig = sg::sim::default_rig();
  const sg::sim::StereoRenderer renderer(rig, std::make_shared<const sg::sim::TextureSet>());
  return sg::tools::generated_hand_eye(renderer, locators, sg::tools::true_base_cam(), seed, 12);
}

TEST(GeneratedHandEye, WithinABoundOfTheTruth) {
  const sg::tools::GeneratedHandEye he = solve(sg::sim::default_rig(), 7000);
  const auto& b = he.result.chosen();
  std::printf("kept %s: residual %.3f mm %.3f deg, off the truth %.3f mm %.4f deg\n",
              b.method.c_str(), b.rms_mm, b.rms_deg, he.error_position_m * 1e3,
              he.error_rotation_rad * 180 / CV_PI);
  EXPECT_EQ(he.views, 12);
  EXPECT_LT(he.error_position_m, 0.5e-3);
  EXPECT_LT(he.error_rotation_rad * 180 / CV_PI, 0.05);
  for (double depth : {0.4, 0.8, 1.2})
    EXPECT_LT(sg::tools::hand_eye_error_at(he.T_base_cam, sg::tools::true_base_cam(), depth),
              0.5e-3);
  EXPECT_GT(b.rms_mm, 0.0);  // rendered corners carry noise: an exact fit would be suspicious
  EXPECT_LT(b.rms_mm, 0.5);
}

TEST(GeneratedHandEye, ABadCalibrationShows) {
  auto off = sg::sim::default_rig();
  off.K1.at<double>(0, 0) *= 1.01;
  off.K1.at<double>(1, 1) *= 1.01;
  const sg::tools::GeneratedHandEye he = solve(off, 7000);
  std::printf("focal length 1 %% long: off the truth %.3f mm %.4f deg\n", he.error_position_m * 1e3,
              he.error_rotation_rad * 180 / CV_PI);
  // The boards seem 1 % farther (about 6 mm at 0.6 m): the hand-eye takes that up.
  EXPECT_GT(sg::tools::hand_eye_error_at(he.T_base_cam, sg::tools::true_base_cam(), 0.6), 1e-3);
}

}  // namespace
