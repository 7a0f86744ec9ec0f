// The pose covariance a calibration's parameter uncertainty causes: nothing without one, the
// depth sigma of a scale error (the baseline's length) as Z * sigma_B / B, and a sigma that
// scales with the square root of the covariance.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <cmath>

#include "calib/calibration_parameters.hpp"
#include "stereo/calibration_pose_covariance.hpp"

namespace sg::stereo {
namespace {

calib::StereoCalibration rig() {
  const cv::Mat K = (cv::Mat_<double>(3, 3) << 620, 0, 320, 0, 620, 240, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 5) << -0.15, 0.05, 0, 0, 0);
  const cv::Mat T = (cv::Mat_<double>(3, 1) << -0.06, 0, 0);
  return calib::make_stereo_calibration({640, 480}, K, D, K, D, cv::Mat::eye(3, 3, CV_64F), T);
}

// A 100 mm square face, 3 x 3 points, at depth z in front of the left camera.
std::vector<cv::Vec3d> face(double z) {
  std::vector<cv::Vec3d> p;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j) p.emplace_back(0.05 * i, 0.05 * j, z);
  return p;
}

cv::Mat covariance_of(const calib::StereoCalibration& c, const std::string& name, double sigma) {
  const std::vector<std::string> names = calib::parameter_names(c);
  const int n = calib::parameter_count(c);
  cv::Mat S = cv::Mat::zeros(n, n, CV_64F);
  for (int i = 0; i < n; ++i)
    if (names[static_cast<size_t>(i)] == name) S.at<double>(i, i) = sigma * sigma;
  return S;
}

TEST(CalibrationPoseCovariance, ZeroWithoutTheCalibrationsCovariance) {
  const cv::Matx66d C = calibration_pose_covariance(rig(), face(0.8));
  EXPECT_EQ(cv::norm(C), 0.0);
}

TEST(CalibrationPoseCovariance, BaselineLengthGivesDepthSigmaProportionalToDepth) {
  calib::StereoCalibration c = rig();
  c.parameter_covariance = covariance_of(c, "tx", 0.06e-3);  // 0.1 % of the baseline
  for (double z : {0.4, 0.8, 1.2}) {
    const cv::Matx66d C = calibration_pose_covariance(c, face(z));
    EXPECT_NEAR(std::sqrt(C(5, 5)), z * 1e-3, 0.05 * z * 1e-3) << "z " << z;
    EXPECT_LT(std::sqrt(C(3, 3) + C(4, 4)), 0.05 * z * 1e-3) << "z " << z;
    EXPECT_LT(std::sqrt(C(0, 0) + C(1, 1) + C(2, 2)), 1e-6) << "z " << z;
  }
}

TEST(CalibrationPoseCovariance, SigmaScalesWithTheParameterSigma) {
  calib::StereoCalibration c = rig();
  c.parameter_covariance = covariance_of(c, "cx2", 0.2);
  const cv::Matx66d C1 = calibration_pose_covariance(c, face(0.8));
  c.parameter_covariance = covariance_of(c, "cx2", 0.4);
  const cv::Matx66d C2 = calibration_pose_covariance(c, face(0.8));
  ASSERT_GT(C1(5, 5), 0.0);
  EXPECT_NEAR(std::sqrt(C2(5, 5) / C1(5, 5)), 2.0, 0.02);
  // A disparity offset of 0.2 px at 0.8 m: Z^2 / (f B) * 0.2 = 3.4 mm of depth.
  EXPECT_NEAR(std::sqrt(C1(5, 5)), 0.8 * 0.8 / (620 * 0.06) * 0.2, 0.3e-3);
}

TEST(CalibrationPoseCovariance, TriangulatesRawPixelsBackToThePoint) {
  const calib::StereoCalibration c = rig();
  const cv::Vec3d X(0.1, -0.05, 0.9);
  std::vector<cv::Point3d> pts{cv::Point3d(X)}, pr{cv::Point3d(X + cv::Vec3d(c.T))};
  std::vector<cv::Point2d> ul, ur;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), c.K1, c.D1, ul);
  cv::projectPoints(pr, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), c.K2, c.D2, ur);
  EXPECT_LT(cv::norm(triangulate_raw(c, ul[0], ur[0]) - X), 1e-9);
}

}  // namespace
}  // namespace sg::stereo
