// The shared rotation conventions against OpenCV's Rodrigues (an independent implementation).
#include "geometry/rotation.hpp"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <cmath>

namespace sg::geometry {
namespace {

cv::Matx33d rodrigues(const cv::Vec3d& rv) {
  cv::Matx33d R;
  cv::Rodrigues(rv, R);
  return R;
}

TEST(Rotation, AngleOfKnownRotations) {
  cv::RNG rng(3);
  for (int i = 0; i < 200; ++i) {
    cv::Vec3d axis(rng.gaussian(1), rng.gaussian(1), rng.gaussian(1));
    axis /= cv::norm(axis);
    const double angle = rng.uniform(0.0, CV_PI);
    EXPECT_NEAR(rotation_angle(rodrigues(axis * angle)), angle, 1e-12) << angle;
  }
  EXPECT_NEAR(rotation_angle(cv::Matx33d::eye()), 0.0, 1e-15);
  // Small angles keep their relative precision (an arccos of the trace would give 0 or 1e-8).
  EXPECT_NEAR(rotation_angle(rodrigues({1e-9, 0, 0})), 1e-9, 1e-15);
  EXPECT_NEAR(rotation_angle(rodrigues({0, 0, CV_PI})), CV_PI, 1e-12);
}

TEST(Rotation, AngleBetweenIsSymmetricAndRelative) {
  const cv::Matx33d a = rodrigues({0.3, -0.2, 0.5}), b = rodrigues({0.1, 0.4, -0.3});
  EXPECT_NEAR(rotation_angle_between(a, b), rotation_angle_between(b, a), 1e-12);
  EXPECT_NEAR(rotation_angle_between(a, a), 0.0, 1e-12);
  const cv::Matx33d d = rodrigues({0, 0.01, 0});
  EXPECT_NEAR(rotation_angle_between(a, a * d), 0.01, 1e-12);
}

TEST(Rotation, QuaternionRoundTripWithNonNegativeW) {
  cv::RNG rng(5);
  for (int i = 0; i < 200; ++i) {
    const cv::Vec3d rv(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
    const cv::Matx33d R = rodrigues(rv);
    const cv::Vec4d q = quaternion_wxyz(R);
    EXPECT_GE(q[0], 0.0);
    EXPECT_NEAR(cv::norm(q), 1.0, 1e-12);
    EXPECT_LT(cv::norm(rotation_from_wxyz(q) - R, cv::NORM_INF), 1e-12);
    // (w, x, y, z): the vector part is the axis times sin(angle / 2).
    const double angle = cv::norm(rv);
    const double s = std::sin(angle / 2) * (std::cos(angle / 2) < 0 ? -1 : 1);  // w >= 0
    EXPECT_LT(cv::norm(cv::Vec3d(q[1], q[2], q[3]) - rv / angle * s), 1e-9);
  }
  // A quaternion that is not unit length is normalised; its negation is the same rotation.
  const cv::Matx33d R = rotation_from_wxyz({2, 0, 0, 2});
  EXPECT_LT(cv::norm(R - rodrigues({0, 0, CV_PI / 2}), cv::NORM_INF), 1e-12);
  EXPECT_LT(cv::norm(rotation_from_wxyz({-1, 0, 0, -1}) - R, cv::NORM_INF), 1e-12);
}

}  // namespace
}  // namespace sg::geometry
