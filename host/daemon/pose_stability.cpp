#include "daemon/pose_stability.hpp"
#include "geometry/rotation.hpp"

#include <algorithm>
#include <cmath>

namespace sg::daemon {

bool PoseStability::add(const cv::Affine3d& T) {
  auto agrees = [&](const cv::Affine3d& a, const cv::Affine3d& b) {
    return cv::norm(a.translation() - b.translation()) <= tol_.position_m &&
           geometry::rotation_angle_between(a.rotation(), b.rotation()) <= tol_.rotation_rad;
  };
  // Keep only the poses that agree with the newest one; a jump restarts the window.
  while (!poses_.empty() && !agrees(poses_.front(), T)) poses_.pop_front();
  std::deque<cv::Affine3d> kept;
  for (const auto& p : poses_)
    if (agrees(p, T)) kept.push_back(p);
  poses_ = std::move(kept);
  poses_.push_back(T);
  while (static_cast<int>(poses_.size()) > tol_.frames) poses_.pop_front();
  if (static_cast<int>(poses_.size()) < tol_.frames) return false;
  for (size_t i = 0; i < poses_.size(); ++i)
    for (size_t j = i + 1; j < poses_.size(); ++j)
      if (cv::norm(poses_[i].translation() - poses_[j].translation()) > tol_.position_m)
        return false;
  return true;
}

cv::Affine3d PoseStability::mean() const {
  if (poses_.empty()) return cv::Affine3d::Identity();
  cv::Vec3d t(0, 0, 0);
  for (const auto& p : poses_) t += p.translation();
  t *= 1.0 / static_cast<double>(poses_.size());
  return cv::Affine3d(poses_.back().rotation(), t);
}

}  // namespace sg::daemon
