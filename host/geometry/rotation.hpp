// Rotations as the host passes them around: OpenCV 3x3 matrices, unit quaternions (w, x, y, z)
// on the wire and in YAML. The arithmetic is Eigen's (AngleAxis, Quaternion); this header only
// fixes the conventions once for every module.
#pragma once

#include <opencv2/core.hpp>

namespace sg::geometry {

// The angle (rad, 0..pi) of the rotation R: the length of its rotation vector.
double rotation_angle(const cv::Matx33d& R);

// The angle (rad, 0..pi) of the rotation that takes a to b (of a^T b).
double rotation_angle_between(const cv::Matx33d& a, const cv::Matx33d& b);

// The unit quaternion (w, x, y, z) of R, sign chosen so that w >= 0.
cv::Vec4d quaternion_wxyz(const cv::Matx33d& R);

// The rotation of the quaternion (w, x, y, z), normalised first (it must not be zero).
cv::Matx33d rotation_from_wxyz(const cv::Vec4d& q);

}  // namespace sg::geometry
