// OpenCV's stereo sample (9x6 chessboard, 13 pairs, 640x480): the published left-camera RMS
// (modules/python/test/test_calibration.py: 0.196334638034 with findChessboardCorners,
// cornerSubPix 5x5 / EPS|COUNT 30 0.1, calibrateCamera flags 0) and a stereo RMS below 0.5 px.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>

#include "calib/calibrate_stereo.hpp"
#include "test_data.hpp"

namespace sg::calib {
namespace {

std::vector<std::string> files(const char* side) {
  std::vector<std::string> out;
  for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
    char name[32];
    std::snprintf(name, sizeof name, "%s%02d.jpg", side, i);
    out.push_back(test::data_path(std::string("stereo-calib-opencv/") + name).string());
  }
  return out;
}

}  // namespace

TEST(RealStereoCalib, LeftCameraMatchesThePublishedRecipe) {
  SG_REQUIRE_DATA("stereo-calib-opencv/left01.jpg");
  std::vector<cv::Mat> imgs;
  for (const auto& f : files("left")) imgs.push_back(cv::imread(f, cv::IMREAD_GRAYSCALE));
  CalibrateOptions o;
  o.board = Board{BoardKind::chessboard, 9, 6, 1.0, 0.0, ""};
  o.detect.subpix_half_window = 5;
  o.detect.subpix_epsilon = 0.1;
  o.detect.subpix_iterations = 30;
  o.detect.adapt_window = false;
  o.camera_flags = 0;
  cv::Mat K, D;
  const double rms = calibrate_camera(imgs, o, &K, &D);
  std::printf("left RMS %.6f px (published 0.196334638), fx %.3f fy %.3f cx %.3f cy %.3f\n", rms,
              K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2));
  EXPECT_NEAR(rms, 0.196334638034, 0.01);
  // The published camera matrix, with the published test's L1 tolerance.
  const cv::Mat Kp = (cv::Mat_<double>(3, 3) << 532.80992189, 0, 342.4952186, 0, 532.93346422,
                      233.8879292, 0, 0, 1);
  EXPECT_LT(cv::norm(K, Kp, cv::NORM_L1), 10.0);
}

TEST(RealStereoCalib, StereoRmsIsBelowHalfAPixel) {
  SG_REQUIRE_DATA("stereo-calib-opencv/left01.jpg");
  CalibrateOptions o;
  o.board = Board{BoardKind::chessboard, 9, 6, 0.025, 0.0, ""};
  const CalibrationReport r = calibrate_stereo_files(files("left"), files("right"), o);
  std::printf("stereo RMS %.4f px, left %.4f, right %.4f, baseline %.4f squares\n",
              r.calib.rms_stereo, r.calib.rms_left, r.calib.rms_right, cv::norm(r.calib.T) / 0.025);
  EXPECT_EQ(r.views_used, 13);
  EXPECT_EQ(r.views_rejected, 0);
  EXPECT_LT(r.calib.rms_stereo, 0.5);
  // A horizontal rig of about 3.34 squares (stereo-calib-opencv README).
  EXPECT_NEAR(cv::norm(r.calib.T) / 0.025, 3.34, 0.1);
  EXPECT_LT(r.calib.T.at<double>(0), 0.0);
  ASSERT_EQ(r.calib.per_view_errors.rows, 13);
  ASSERT_TRUE(r.calib.has_rectification());
}

}  // namespace sg::calib
