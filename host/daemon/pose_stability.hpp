// "The pose is stable": the last N poses of the part agree within a tolerance (position spread
// of the origin, rotation of each against the newest). A pose far from the others restarts the
// window, so a part that is still moving (or a wrong detection) never triggers a grasp.
#pragma once

#include <opencv2/core/affine.hpp>

#include <deque>

namespace sg::daemon {

struct StabilityTolerance {
  int frames = 3;
  double position_m = 0.002;
  double rotation_rad = 0.0175;
};

class PoseStability {
 public:
  explicit PoseStability(StabilityTolerance tol) : tol_(tol) {}

  // Adds the newest pose; true when the last `frames` poses agree.
  bool add(const cv::Affine3d& T);
  void reset() { poses_.clear(); }
  int count() const { return static_cast<int>(poses_.size()); }
  // Mean of the agreeing window (position averaged, rotation of the newest); valid after add()
  // returned true.
  cv::Affine3d mean() const;

 private:
  StabilityTolerance tol_;
  std::deque<cv::Affine3d> poses_;
};

}  // namespace sg::daemon
