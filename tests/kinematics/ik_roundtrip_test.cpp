// FK -> IK round trip on >= 100,000 random joint vectors per shipped arm, in double and float.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "arm_files.hpp"
#include "core/kinematics/inverse.hpp"

namespace {

using armfw::kMaxJoints;

constexpr int kSamples = 100000;

template <class T>
struct Bounds;
template <>
struct Bounds<double> {
  static constexpr double kPos = 1e-9, kRot = 1e-9, kJointFloor = 1e-7, kJointScale = 1e-12;
};
template <>
struct Bounds<float> {
  static constexpr double kPos = 1e-4, kRot = 1e-4, kJointFloor = 1e-3, kJointScale = 1e-4;
};

// Distance of q from the closest singular configuration of the generic 8-branch case:
// |sin(theta5)|, |sin(gamma)| of the elbow, and the shoulder radius r (wrist centre distance
// from the joint-1 offset cylinder).
template <class T>
double genericity(const armfw::ArmModel<T>& m, const double q[kMaxJoints]) {
  armfw::ArmModel<double> md;
  for (int i = 0; i < kMaxJoints; ++i) {
    md.link[i] = {m.link[i].a,    m.link[i].d, m.link[i].ca, m.link[i].sa, m.link[i].theta_offset,
                  m.link[i].alpha};
  }
  const double th5 = q[4] + md.link[4].theta_offset, th3 = q[2] + md.link[2].theta_offset;
  const double phi = std::atan2(md.link[2].sa * md.link[3].d, md.link[2].a);
  armfw::Transform<double> t = armfw::link_transform(md.link[0], q[0]);
  for (int i = 1; i < 4; ++i) t = t * armfw::link_transform(md.link[i], q[i]);
  const double h = md.link[1].d + md.link[2].d;
  const double rho2 = t.p.x * t.p.x + t.p.y * t.p.y;
  const double r = std::sqrt(std::max(0.0, rho2 - h * h));
  return std::min({std::fabs(std::sin(th5)), std::fabs(std::sin(th3 - phi)), r});
}

template <class T>
void roundtrip(const std::string& arm, uint64_t seed) {
  const armfw::ArmConfig cfg = sg::test::shipped_arm(arm);
  armfw::ArmModel<T> m;
  ASSERT_TRUE(m.load(cfg));
  std::mt19937_64 rng(seed);
  double worst_pos = 0, worst_rot = 0, worst_joint = 0;
  int generic = 0, eight = 0, missing = 0;
  for (int k = 0; k < kSamples; ++k) {
    double qd[kMaxJoints];
    sg::test::random_joints(cfg, rng, qd);
    T q[kMaxJoints];
    for (int i = 0; i < kMaxJoints; ++i) q[i] = static_cast<T>(qd[i]);
    const armfw::Pose<T> target = armfw::fk_tcp(m, q);
    armfw::IkSolution<T> sol[armfw::kMaxIkSolutions];
    armfw::IkStatus st;
    const int n = armfw::solve_ik(m, target, q, sol, &st);
    ASSERT_GE(n, 1) << arm << " sample " << k;
    double best_joint = 1e9;
    for (int s = 0; s < n; ++s) {
      const armfw::Pose<T> got = armfw::fk_tcp(m, sol[s].q);
      const double dp = norm(got.p - target.p);
      const double dr = armfw::rotation_distance(got.R, target.R);
      ASSERT_TRUE(std::isfinite(dp) && std::isfinite(dr)) << arm << " sample " << k;
      worst_pos = std::max(worst_pos, dp);
      worst_rot = std::max(worst_rot, dr);
      double dj = 0;
      for (int i = 0; i < kMaxJoints; ++i)
        dj = std::max(dj, sg::test::wrapped_diff(sol[s].q[i], q[i]));
      best_joint = std::min(best_joint, dj);
    }
    // The original must be among the solutions. Near a singularity the individual joint
    // angles are ill-conditioned (the pose is not), so the allowance grows as 1/genericity.
    const double g = genericity(m, qd);
    if (best_joint > std::max(Bounds<T>::kJointFloor, Bounds<T>::kJointScale / g)) {
      ++missing;
      std::printf("  sample %d: genericity %.3g, joint match %.3g, q =", k, g, best_joint);
      for (double v : qd) std::printf(" %.9g", v);
      std::printf("\n");
    }
    worst_joint = std::max(worst_joint, best_joint);
    EXPECT_EQ(st, armfw::IkStatus::kOk) << arm << " sample " << k;
    if (g > 1e-3) {
      ++generic;
      if (n == 8) ++eight;
      for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b) {
          double dj = 0;
          for (int i = 0; i < kMaxJoints; ++i)
            dj = std::max(dj, sg::test::wrapped_diff(sol[a].q[i], sol[b].q[i]));
          ASSERT_GT(dj, 1e-6) << arm << " sample " << k << ": branches " << a << " and " << b
                              << " coincide";
        }
    }
  }
  EXPECT_LT(worst_pos, Bounds<T>::kPos) << arm;
  EXPECT_LT(worst_rot, Bounds<T>::kRot) << arm;
  EXPECT_EQ(missing, 0) << arm << ": original joint vector not among the solutions, worst "
                        << worst_joint << " rad";
  EXPECT_GT(generic, kSamples * 9 / 10) << arm;
  EXPECT_EQ(eight, generic) << arm << ": generic poses without 8 solutions";
  std::printf(
      "%s %s: worst position %.3g m, rotation %.3g rad, joint match %.3g rad, %d/%d "
      "generic with 8 branches\n",
      arm.c_str(), sizeof(T) == 8 ? "double" : "float", worst_pos, worst_rot, worst_joint, eight,
      generic);
}

TEST(IkRoundTrip, Puma560Double) {
  roundtrip<double>("puma560", 1);
}
TEST(IkRoundTrip, Puma560Float) {
  roundtrip<float>("puma560", 2);
}
TEST(IkRoundTrip, Desktop6Double) {
  roundtrip<double>("desktop6", 3);
}
TEST(IkRoundTrip, Desktop6Float) {
  roundtrip<float>("desktop6", 4);
}

}  // namespace
