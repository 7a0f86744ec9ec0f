#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include "calib/stereo_calibration.hpp"
#include "stereo/rectifier.hpp"
#include "stereo/triangulate.hpp"

namespace sg::stereo {
namespace {

calib::StereoCalibration rig() {
  const cv::Mat K = (cv::Mat_<double>(3, 3) << 600, 0, 320, 0, 602, 240, 0, 0, 1);
  const cv::Mat K2 = (cv::Mat_<double>(3, 3) << 605, 0, 316, 0, 606, 244, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 5) << -0.12, 0.05, 0.001, -0.0005, 0.0);
  const cv::Mat D2 = (cv::Mat_<double>(1, 5) << -0.10, 0.04, -0.0008, 0.0004, 0.0);
  cv::Mat R;
  cv::Rodrigues(cv::Vec3d(0.01, -0.02, 0.005), R);
  const cv::Mat T = (cv::Mat_<double>(3, 1) << -0.06, 0.0008, 0.0005);
  return calib::make_stereo_calibration({640, 480}, K, D, K2, D2, R, T);
}

}  // namespace

TEST(Triangulate, RectifiedAndGeneralPathsRecoverTheProjectedPoint) {
  const calib::StereoCalibration c = rig();
  const Rectifier rect(c);
  const RectifiedRig rr(c);
  for (cv::Point3d X : {cv::Point3d(0.05, -0.03, 0.6), cv::Point3d(-0.1, 0.08, 0.85),
                        cv::Point3d(0.0, 0.0, 0.42)}) {
    std::vector<cv::Point2f> pl, pr;
    cv::projectPoints(std::vector<cv::Point3f>{cv::Point3f(X)}, cv::Vec3d(0, 0, 0),
                      cv::Vec3d(0, 0, 0), c.K1, c.D1, pl);
    cv::Vec3d rv;
    cv::Rodrigues(c.R, rv);
    cv::projectPoints(std::vector<cv::Point3f>{cv::Point3f(X)}, rv, cv::Vec3d(c.T), c.K2, c.D2, pr);
    const auto gen = triangulate_points(c, pl, pr, 0.2);
    ASSERT_TRUE(gen[0].valid);
    EXPECT_NEAR(cv::norm(gen[0].p - X), 0.0, 1e-4);
    const auto l = rect.rectify_left_points(pl);
    const auto r = rect.rectify_right_points(pr);
    EXPECT_NEAR(l[0].y, r[0].y, 1e-3);  // rectified: same row
    const Triangulated t = rr.triangulate(l[0].x, l[0].y, l[0].x - r[0].x, 0.2);
    ASSERT_TRUE(t.valid);
    EXPECT_NEAR(cv::norm(t.p - X), 0.0, 1e-4);
    // dZ = Z^2 / (f B) dd (Z of the rectified frame, within 2 % of the left camera's z here)
    const double expect_sigma = X.z * X.z / (rr.focal() * rr.baseline()) * 0.2;
    EXPECT_NEAR(t.sigma_z, expect_sigma, 0.02 * expect_sigma);
    // Round trip rectified -> raw.
    const auto back = rect.unrectify_left_points(l);
    EXPECT_NEAR(cv::norm(back[0] - pl[0]), 0.0, 1e-3);
  }
}

// Rectifying a rectangle only (tracking) gives there what the whole image gives, and 0 elsewhere;
// a BGR image is rectified as its grey.
TEST(Rectifier, AreaIsTheWholeImagesPart) {
  const calib::StereoCalibration c = rig();
  const Rectifier rect(c);
  cv::Mat bgr(480, 640, CV_8UC3);
  cv::randu(bgr, 0, 255);
  for (const auto cam : {Rectifier::Camera::left, Rectifier::Camera::right}) {
    const cv::Mat whole = rect.rectify_grey(cam, bgr);
    ASSERT_EQ(whole.type(), CV_8UC1);
    for (const cv::Rect a : {cv::Rect(100, 50, 200, 120), cv::Rect(-30, 400, 120, 200)}) {
      const cv::Mat part = rect.rectify_grey(cam, bgr, a);
      ASSERT_EQ(part.size(), whole.size());
      const cv::Rect in = a & cv::Rect(0, 0, 640, 480);
      EXPECT_EQ(cv::norm(part(in), whole(in), cv::NORM_INF), 0.0);
      cv::Mat outside = part.clone();
      outside(in).setTo(0);
      EXPECT_EQ(cv::countNonZero(outside), 0);
    }
    const cv::Mat rows = rect.rectify_grey(cam, bgr, cv::Rect(0, 200, 640, 60));
    EXPECT_EQ(cv::norm(rows.rowRange(200, 260), whole.rowRange(200, 260), cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::countNonZero(rows.rowRange(0, 200)), 0);
  }
}

TEST(Triangulate, RejectsNonPositiveDisparity) {
  const RectifiedRig rr(600, 320, 240, 0.06);
  EXPECT_FALSE(rr.triangulate(100, 100, 0.0, 0.2).valid);
  EXPECT_FALSE(rr.triangulate(100, 100, -3.0, 0.2).valid);
  const Triangulated t = rr.triangulate(320, 240, 60.0, 0.5);
  EXPECT_NEAR(t.p.z, 0.6, 1e-12);
  EXPECT_NEAR(t.sigma_z, 0.36 / 36.0 * 0.5, 1e-12);
}

}  // namespace sg::stereo
