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

TEST(ModelViews, SteepestViewOfTheTable) {
  const cv::Size size(640, 480);
  const double f = 600;
  const auto rig = pinhole(f, size);
  // Looking straight down (camera z along the base's -z): the steepest view is at the corners.
  const cv::Matx33d down = cv::Affine3d(cv::Vec3d(CV_PI, 0, 0)).rotation();
  EXPECT_NEAR(sg::locate::max_view_angle_deg(rig, down), deg(std::atan(std::hypot(320, 240) / f)),
              1e-3);
  // Tilted 40 deg about the camera's x axis towards the horizon: the image's top edge (-y) looks
  // farther. Its middle sees 40 + atan(240 / f); its corners more, but less than 40 + the
  // corner's angle.
  const cv::Matx33d tilted = down * cv::Affine3d(cv::Vec3d(-40.0 * CV_PI / 180.0, 0, 0)).rotation();
  const double v = sg::locate::max_view_angle_deg(rig, tilted);
  EXPECT_GT(v, 40 + deg(std::atan(240 / f)) - 1e-3);
  EXPECT_LT(v, 40 + deg(std::atan(std::hypot(320, 240) / f)));
  // The ladder up to the first tilt at or beyond that view: the last one covers it, the one
  // before does not.
  const auto tilts = sg::locate::tilts_for_view_angle(v);
  ASSERT_GE(tilts.size(), 3u);
  EXPECT_GE(tilts.back(), v);
  EXPECT_LT(tilts[tilts.size() - 2], v);
  // Looking up: no line of sight meets the table.
  EXPECT_THROW(sg::locate::max_view_angle_deg(rig, cv::Matx33d::eye()), std::invalid_argument);
}

}  // namespace
