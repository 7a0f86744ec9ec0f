#include "geometry/rotation.hpp"

#include <Eigen/Geometry>

namespace sg::geometry {
namespace {

// cv::Matx33d stores its elements row by row.
using RowMajor3d = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

Eigen::Matrix3d to_eigen(const cv::Matx33d& R) {
  return Eigen::Map<const RowMajor3d>(R.val);
}

}  // namespace

double rotation_angle(const cv::Matx33d& R) {
  return Eigen::AngleAxisd(to_eigen(R)).angle();
}

double rotation_angle_between(const cv::Matx33d& a, const cv::Matx33d& b) {
  return rotation_angle(a.t() * b);
}

cv::Vec4d quaternion_wxyz(const cv::Matx33d& R) {
  Eigen::Quaterniond q(to_eigen(R));
  q.normalize();
  const double s = q.w() < 0 ? -1.0 : 1.0;
  return {s * q.w(), s * q.x(), s * q.y(), s * q.z()};
}

cv::Matx33d rotation_from_wxyz(const cv::Vec4d& q) {
  cv::Matx33d R;
  Eigen::Map<RowMajor3d>(R.val) =
      Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  return R;
}

}  // namespace sg::geometry
