#include "core/kinematics/classify.hpp"

#include <cmath>
#include <cstdio>

#include "core/kinematics/arm_model.hpp"

namespace armfw {
namespace {

KinematicClass refuse(char* reason, size_t n, int joint, const char* field, const char* why,
                      float value) {
  if (reason && n > 0)
    std::snprintf(reason, n, "joints[%d].%s = %g: %s", joint, field, static_cast<double>(value),
                  why);
  return KinematicClass::kUnsupported;
}

int quarter_of(float alpha) {
  double a, ca, sa;
  int q;
  detail::snap_twist<double>(alpha, a, ca, sa, q);
  return q;
}

}  // namespace

KinematicClass classify(const ArmConfig& cfg, char* reason, size_t n) {
  if (reason && n > 0) reason[0] = '\0';
  if (cfg.joint_count != kMaxJoints) {
    if (reason && n > 0)
      std::snprintf(reason, n, "joints: need 6 revolute joints, got %d", cfg.joint_count);
    return KinematicClass::kUnsupported;
  }
  const JointConfig* j = cfg.joints;
  for (int i = 0; i < kMaxJoints; ++i) {
    const DhRow& r = j[i].dh;
    if (!std::isfinite(r.a) || !std::isfinite(r.alpha) || !std::isfinite(r.d) ||
        !std::isfinite(r.theta_offset))
      return refuse(reason, n, i, "dh", "not a finite number", r.a);
  }
  constexpr float kZero = 1e-6f;
  const int perpendicular[] = {0, 2, 3, 4};
  for (int i : perpendicular) {
    const int q = quarter_of(j[i].dh.alpha);
    if (q != 1 && q != 3)
      return refuse(reason, n, i, "alpha", "must be +-pi/2 for the ortho-parallel class",
                    j[i].dh.alpha);
  }
  if (quarter_of(j[1].dh.alpha) != 0)
    return refuse(reason, n, 1, "alpha", "must be 0 (joint axes 2 and 3 parallel)", j[1].dh.alpha);
  if (std::fabs(j[3].dh.a) > kZero)
    return refuse(reason, n, 3, "a", "must be 0 (spherical wrist)", j[3].dh.a);
  if (std::fabs(j[4].dh.a) > kZero)
    return refuse(reason, n, 4, "a", "must be 0 (spherical wrist)", j[4].dh.a);
  if (std::fabs(j[4].dh.d) > kZero)
    return refuse(reason, n, 4, "d", "must be 0 (spherical wrist)", j[4].dh.d);
  if (std::fabs(j[1].dh.a) <= kZero)
    return refuse(reason, n, 1, "a", "upper arm length must not be 0", j[1].dh.a);
  if (std::hypot(j[2].dh.a, j[3].dh.d) <= kZero)
    return refuse(reason, n, 3, "d", "forearm length (a3, d4) must not be 0", j[3].dh.d);
  return KinematicClass::kOrthoParallelSphericalWrist;
}

}  // namespace armfw
