#include "daemon/reachability.hpp"

#include <cmath>
#include <stdexcept>

#include "core/kinematics/inverse.hpp"

namespace sg::daemon {
namespace {

armfw::Pose<double> to_armfw(const cv::Affine3d& T) {
  armfw::Pose<double> p;
  const cv::Matx33d R = T.rotation();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p.R[r][c] = R(r, c);
  const cv::Vec3d t = T.translation();
  p.p = {t[0], t[1], t[2]};
  return p;
}

const char* why_of(armfw::IkStatus s) {
  switch (s) {
    case armfw::IkStatus::kOk:
      return "ok";
    case armfw::IkStatus::kOutOfReach:
      return "out_of_reach";
    case armfw::IkStatus::kOrientationUnreachable:
      return "orientation_unreachable";
    case armfw::IkStatus::kAllBranchesLimited:
      return "all_branches_limited";
    case armfw::IkStatus::kBadInput:
      return "bad_pose";
  }
  return "unknown";
}

}  // namespace

armfw::Pose3 to_pose3(const cv::Affine3d& T) {
  armfw::Pose<double> p = to_armfw(T);
  const armfw::Quat<double> q = armfw::to_quat(p.R);
  armfw::Pose3 out;
  for (int i = 0; i < 3; ++i) out.p[i] = static_cast<float>(T.translation()[i]);
  out.q[0] = static_cast<float>(q.w);
  out.q[1] = static_cast<float>(q.x);
  out.q[2] = static_cast<float>(q.y);
  out.q[3] = static_cast<float>(q.z);
  return out;
}

ReachabilityCheck::ReachabilityCheck(const armfw::ArmConfig& arm) {
  if (!model_.load(arm))
    throw std::invalid_argument(std::string("arm ") + arm.arm_model +
                                ": D-H table not usable by the closed-form IK");
}

Reach ReachabilityCheck::check(const cv::Affine3d& T_grasp, const std::array<double, 6>& q_now,
                               double approach_m) const {
  const cv::Affine3d half_turn(cv::Vec3d(0, 0, CV_PI));
  Reach best;
  best.why = "out_of_reach";
  double best_cost = 1e300;
  for (int twin = 0; twin < 2; ++twin) {
    const cv::Affine3d T = twin ? T_grasp * half_turn : T_grasp;
    const cv::Affine3d pre = T * cv::Affine3d(cv::Matx33d::eye(), cv::Vec3d(0, 0, -approach_m));
    double q[armfw::kMaxJoints], qp[armfw::kMaxJoints];
    const armfw::IkStatus s = armfw::ik_nearest(model_, to_armfw(T), q_now.data(), q);
    if (s != armfw::IkStatus::kOk) {
      if (!best.ok) best.why = why_of(s);
      continue;
    }
    const armfw::IkStatus sp = armfw::ik_nearest(model_, to_armfw(pre), q, qp);
    if (sp != armfw::IkStatus::kOk) {
      if (!best.ok) best.why = std::string("pregrasp_") + why_of(sp);
      continue;
    }
    double cost = 0;
    for (int i = 0; i < armfw::kMaxJoints; ++i)
      cost += std::abs(q[i] - q_now[static_cast<size_t>(i)]);
    if (cost < best_cost) {
      best_cost = cost;
      best.ok = true;
      best.twin = twin != 0;
      best.T_base_tcp = T;
      best.why.clear();
      for (int i = 0; i < armfw::kMaxJoints; ++i) best.q[static_cast<size_t>(i)] = q[i];
    }
  }
  return best;
}

}  // namespace sg::daemon
