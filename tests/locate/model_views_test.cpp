// The model's simulated view tilts from the cell's geometry: the tilt ladder, and the steepest
// view a camera has of the base's XY plane against a closed form on an undistorted camera.
#include <gtest/gtest.h>

#include <opencv2/core/affine.hpp>

#include <cmath>
#include <stdexcept>

#include "calib/stereo_calibration.hpp"
#include "locate/model_views.hpp"

namespace {

sg::calib::StereoCalibration pinhole(double f, cv::Size size) {
  const cv::Mat K =
      (cv::Mat_<double>(3, 3) << f, 0, size.width / 2.0, 0, f, size.height / 2.0, 0, 0, 1);
  const cv::Mat D = cv::Mat::zeros(1, 5, CV_64F);
  const cv::Mat T = (cv::Mat_<double>(3, 1) << -0.1, 0, 0);
  return sg::calib::make_stereo_calibration(size, K, D, K.clone(), D.clone(),
                                            cv::Mat::eye(3, 3, CV_64F), T);
}

double deg(double rad) {
  return rad * 180.0 / CV_PI;
}

TEST(ModelViews, TiltsCoverTheViewAngle) {
  using sg::locate::tilts_for_view_angle;
  EXPECT_EQ(tilts_for_view_angle(0), (std::vector<double>{35}));
  EXPECT_EQ(tilts_for_view_angle(35), (std::vector<double>{35}));
  EXPECT_EQ(tilts_for_view_angle(50), (std::vector<double>{35, 55}));
  EXPECT_EQ(tilts_for_view_angle(60), (std::vector<double>{35, 55, 70}));
  EXPECT_EQ(tilts_for_view_angle(75), (std::vector<double>{35, 55, 70, 78}));
  EXPECT_EQ(tilts_for_view_angle(90), (std::vector<double>{35, 55, 70, 78}));
  EXPECT_THROW(tilts_for_view_angle(-1), std::invalid_argument);
  EXPECT_THROW(tilts_for_view_angle(91), std::invalid_argument);
  EXPECT_THROW(tilts_for_view_angle(std::nan("")), std::invalid_argument);
}

TEST(ModelViews, CoverTheCellsSteepestView) {
  using sg::locate::views_cover;
  EXPECT_TRUE(views_cover({35, 55, 70}, 60));   // the default model, a camera at 30 deg
  EXPECT_TRUE(views_cover({35, 55}, 50));       // the simulated cell (50.5 deg)
  EXPECT_FALSE(views_cover({35, 55}, 60));      // 60 deg needs the 70 deg views
  EXPECT_FALSE(views_cover({35, 55, 70}, 72));  // beyond 70: the 78 deg views
  EXPECT_TRUE(views_cover({40, 66}, 60));       // tilts of its own, within 5 deg of 70
  EXPECT_FALSE(views_cover({}, 10));            // no simulated views at all
}

TEST(ModelViews, SteepestViewOfTheTable) {
  const cv::Size size(640, 480);
  const double f = 600;
  const auto rig = pinhole(f, size);
  const double corner = deg(std::atan(std::hypot(320, 240) / f));  // off the axis
  // Looking straight down from 0.8 m (camera z along the base's -z): every table point is 0.8 m
  // deep, the steepest view is at the corners; a depth range short of the table meets nothing.
  const cv::Affine3d down(cv::Vec3d(CV_PI, 0, 0), cv::Vec3d(0.3, 0, 0.8));
  EXPECT_NEAR(sg::locate::max_view_angle_deg(rig, down, 1.2), corner, 1e-3);
  EXPECT_THROW(sg::locate::max_view_angle_deg(rig, down, 0.7), std::invalid_argument);
  // Tilted 60 deg about the camera's x axis towards the horizon, 0.5 m up: the image's top edge
  // (-y) looks at or beyond the horizon. With an unbounded depth the steepest view is near 90 deg
  // (the middle of the top edge alone is 60 + atan(240 / f) = 81.8); with 1.2 m it is where a ray
  // meets the table 1.2 m deep, at most 1.2 / cos(corner) along the ray: cos(view) >=
  // 0.5 cos(corner) / 1.2.
  const cv::Affine3d tilted =
      down * cv::Affine3d(cv::Vec3d(-60.0 * CV_PI / 180.0, 0, 0), cv::Vec3d(0, 0, 0));
  const cv::Affine3d up_half(tilted.rotation(), cv::Vec3d(0.3, 0, 0.5));
  const double far = sg::locate::max_view_angle_deg(rig, up_half, 1000);
  const double near = sg::locate::max_view_angle_deg(rig, up_half, 1.2);
  EXPECT_GT(far, 60 + deg(std::atan(240 / f)));
  EXPECT_LT(near, far - 5);
  EXPECT_LE(near, deg(std::acos(0.5 * std::cos(corner * CV_PI / 180) / 1.2)) + 1e-6);
  EXPECT_GT(near, 55);  // the lower rows see the table at 60 deg - half the field and more
  // The ladder up to the first tilt at or beyond that view: the last one covers it, the one
  // before does not.
  const auto tilts = sg::locate::tilts_for_view_angle(near);
  ASSERT_GE(tilts.size(), 3u);
  EXPECT_GE(tilts.back(), near);
  EXPECT_LT(tilts[tilts.size() - 2], near);
  // Looking up, or from below the table: no line of sight meets it.
  EXPECT_THROW(
      sg::locate::max_view_angle_deg(rig, cv::Affine3d(cv::Vec3d(), cv::Vec3d(0, 0, 0.8)), 1.2),
      std::invalid_argument);
  EXPECT_THROW(
      sg::locate::max_view_angle_deg(rig, cv::Affine3d(cv::Vec3d(CV_PI, 0, 0), cv::Vec3d()), 1.2),
      std::invalid_argument);
}

}  // namespace
