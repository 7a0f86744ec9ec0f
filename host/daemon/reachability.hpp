// Can the arm take the part? Closed-form IK on the host copy of the firmware's kinematics core
// (the same code the MCU runs), for the grasp pose and for its twin turned half a turn about the
// tool axis (a parallel gripper closes the same way both ways); the one whose joint solution is
// nearest the arm's current joints wins.
#pragma once

#include <opencv2/core/affine.hpp>

#include <array>
#include <string>

#include "core/arm_config.hpp"
#include "core/kinematics/arm_model.hpp"

namespace sg::daemon {

struct Reach {
  bool ok = false;
  cv::Affine3d T_base_tcp;    // the grasp pose to send (maybe the half-turn twin)
  std::array<double, 6> q{};  // its joint solution
  bool twin = false;          // the half-turn twin was chosen
  std::string why;            // when !ok: "out_of_reach", "orientation_unreachable", ...
};

class ReachabilityCheck {
 public:
  // Throws std::invalid_argument when the arm's D-H table is not of the closed-form class.
  explicit ReachabilityCheck(const armfw::ArmConfig& arm);

  // Also checks the pre-grasp point `approach_m` back along the tool axis.
  Reach check(const cv::Affine3d& T_base_grasp, const std::array<double, 6>& q_now,
              double approach_m) const;

 private:
  armfw::ArmModel<double> model_;
};

// cv::Affine3d <-> the link's pose (position m, quaternion w x y z).
armfw::Pose3 to_pose3(const cv::Affine3d& T);

}  // namespace sg::daemon
