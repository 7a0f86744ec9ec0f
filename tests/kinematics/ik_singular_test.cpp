// Singular and boundary poses: valid solutions or a reasoned refusal, never NaN.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "arm_files.hpp"
#include "core/kinematics/inverse.hpp"

namespace {

using armfw::IkSolution;
using armfw::IkStatus;
using armfw::kMaxIkSolutions;
using armfw::kMaxJoints;
using Model = armfw::ArmModel<double>;

Model model_of(const armfw::ArmConfig& c) {
  Model m;
  EXPECT_TRUE(m.load(c));
  return m;
}

// Every solution finite and reproducing the pose.
void expect_exact(const Model& m, const armfw::Pose<double>& target, const IkSolution<double>* s,
                  int n, double tol = 1e-9) {
  for (int k = 0; k < n; ++k) {
    for (double v : s[k].q) ASSERT_TRUE(std::isfinite(v)) << "solution " << k;
    const armfw::Pose<double> got = armfw::fk_tcp(m, s[k].q);
    EXPECT_LT(norm(got.p - target.p), tol) << "solution " << k;
    EXPECT_LT(armfw::rotation_distance(got.R, target.R), tol) << "solution " << k;
  }
}

TEST(IkSingular, WristAlignedKeepsQ4AtSeed) {
  const Model m = model_of(sg::test::shipped_arm("puma560"));
  const double q[kMaxJoints] = {0.3, 0.9, -1.2, 0.4, 0.0, 0.2};
  const armfw::Pose<double> target = armfw::fk_tcp(m, q);
  const double seed[kMaxJoints] = {0.3, 0.9, -1.2, -0.7, 0.1, 0.0};
  IkSolution<double> s[kMaxIkSolutions];
  IkStatus st;
  const int n = armfw::solve_ik(m, target, seed, s, &st);
  ASSERT_EQ(st, IkStatus::kOk);
  // The wrist flip collapses for the arm branch of the original (the others see the wrist
  // from elsewhere and are regular).
  ASSERT_LT(n, 8);
  expect_exact(m, target, s, n);
  int singular = 0;
  for (int k = 0; k < n; ++k) {
    if (!s[k].wrist_singular) continue;
    ++singular;
    EXPECT_NEAR(s[k].q[3], -0.7, 1e-12);
  }
  EXPECT_GE(singular, 1);
  // The arm branch of the original comes back with q4 + q6 preserved.
  const int b = armfw::best_solution(m, s, n, seed);
  ASSERT_GE(b, 0);
  EXPECT_NEAR(s[b].q[3] + s[b].q[5], 0.6, 1e-9);
}

TEST(IkSingular, NearlyAlignedWristStaysExact) {
  const Model m = model_of(sg::test::shipped_arm("desktop6"));
  for (double q5 : {1e-14, -1e-11, 1e-9, -1e-7, 1e-5, 3.14159265358979, -3.1415926}) {
    const double q[kMaxJoints] = {0.2, 0.5, -0.4, 1.0, q5, -0.3};
    const armfw::Pose<double> target = armfw::fk_tcp(m, q);
    IkSolution<double> s[kMaxIkSolutions];
    const int n = armfw::solve_ik(m, target, q, s);
    ASSERT_GE(n, 4) << "q5 = " << q5;
    expect_exact(m, target, s, n);
  }
}

TEST(IkSingular, ArmStretchedAndFolded) {
  const Model m = model_of(sg::test::shipped_arm("desktop6"));
  // Elbow straight: theta3 = phi (forearm in line with the upper arm), and folded: phi + pi.
  const double phi = std::atan2(m.link[2].sa * m.link[3].d, m.link[2].a);
  for (double gamma : {0.0, 3.14159265358979323846}) {
    const double q3 = std::remainder(gamma + phi - m.link[2].theta_offset, 2 * M_PI);
    const double q[kMaxJoints] = {0.1, -0.3, q3, 0.5, 0.7, 0.2};
    const armfw::Pose<double> target = armfw::fk_tcp(m, q);
    IkSolution<double> s[kMaxIkSolutions];
    const int n = armfw::solve_ik(m, target, q, s);
    ASSERT_GE(n, 2) << "gamma " << gamma;
    EXPECT_LE(n, 4) << "elbow branches must coincide";
    expect_exact(m, target, s, n);
  }
  // Slightly beyond the stretched reach: refused, not NaN.
  const double q[kMaxJoints] = {0.1, -0.3, std::remainder(phi - m.link[2].theta_offset, 2 * M_PI),
                                0.5, 0.7,  0.2};
  armfw::Pose<double> target = armfw::fk_tcp(m, q);
  const armfw::Vec3<double> shoulder{0, 0, m.link[0].d};
  target.p = target.p + 1e-4 * (1.0 / norm(target.p - shoulder)) * (target.p - shoulder);
  IkSolution<double> s[kMaxIkSolutions];
  IkStatus st;
  EXPECT_EQ(armfw::solve_ik(m, target, q, s, &st), 0);
  EXPECT_EQ(st, IkStatus::kOutOfReach);
}

TEST(IkSingular, WristCentreOnBaseAxisKeepsQ1AtSeed) {
  const Model m = model_of(sg::test::shipped_arm("desktop6"));
  ASSERT_EQ(m.link[1].d + m.link[2].d, 0.0);
  // Wrist centre on z0 at 0.30 m; TCP 0.11 m beyond it along the tool z.
  const armfw::Quat<double> qr{0.8, 0.2, -0.5, 0.26};
  armfw::Pose<double> target;
  target.R = armfw::to_matrix(qr);
  const armfw::Vec3<double> wc{0, 0, 0.30};
  target.p = wc + target.R * armfw::Vec3<double>{0, 0, m.link[5].d + m.tool.p.z};
  const double seed[kMaxJoints] = {0.4, 0, 0, 0, 0.5, 0};
  IkSolution<double> s[kMaxIkSolutions];
  IkStatus st;
  const int n = armfw::solve_ik(m, target, seed, s, &st);
  ASSERT_GE(n, 4);
  expect_exact(m, target, s, n);
  bool seed_kept = false;
  for (int k = 0; k < n; ++k) seed_kept = seed_kept || std::fabs(s[k].q[0] - 0.4) < 1e-12;
  EXPECT_TRUE(seed_kept);
}

TEST(IkSingular, JointLimitBoundaries) {
  const armfw::ArmConfig c = sg::test::shipped_arm("puma560");
  const Model m = model_of(c);
  for (int side = 0; side < 2; ++side) {
    double q[kMaxJoints];
    for (int i = 0; i < kMaxJoints; ++i) q[i] = side ? m.q_max[i] : m.q_min[i];
    q[4] = side ? 1.2 : -1.2;  // keep the wrist non-singular
    const armfw::Pose<double> target = armfw::fk_tcp(m, q);
    IkSolution<double> s[kMaxIkSolutions];
    IkStatus st;
    const int n = armfw::solve_ik(m, target, q, s, &st);
    EXPECT_EQ(st, IkStatus::kOk) << "side " << side;
    expect_exact(m, target, s, n);
    const int b = armfw::best_solution(m, s, n, q);
    ASSERT_GE(b, 0);
    for (int i = 0; i < kMaxJoints; ++i) EXPECT_NEAR(s[b].q[i], q[i], 1e-7) << "joint " << i;
  }
}

TEST(IkSingular, ReasonedFailures) {
  armfw::ArmConfig c = sg::test::shipped_arm("desktop6");
  const double q[kMaxJoints] = {0.3, 0.4, -0.6, 0.5, 0.9, -0.2};
  IkSolution<double> s[kMaxIkSolutions];
  IkStatus st;
  {
    const Model m = model_of(c);
    armfw::Pose<double> far = armfw::fk_tcp(m, q);
    far.p = {1.0, 0.0, 0.1};
    EXPECT_EQ(armfw::solve_ik(m, far, q, s, &st), 0);
    EXPECT_EQ(st, IkStatus::kOutOfReach);
    armfw::Pose<double> bad = far;
    bad.p.x = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(armfw::solve_ik(m, bad, q, s, &st), 0);
    EXPECT_EQ(st, IkStatus::kBadInput);
  }
  // Wrist limits that exclude every wrist solution of the pose: orientation unreachable.
  armfw::ArmConfig tight = c;
  const Model m0 = model_of(c);
  const armfw::Pose<double> target = armfw::fk_tcp(m0, q);
  tight.joints[4].q_min = 1.5f;
  tight.joints[4].q_max = 1.6f;
  {
    const Model m = model_of(tight);
    const int n = armfw::solve_ik(m, target, q, s, &st);
    EXPECT_EQ(n, 8);
    EXPECT_EQ(st, IkStatus::kOrientationUnreachable);
    EXPECT_EQ(armfw::best_solution(m, s, n, q), -1);
  }
  // A base limit that excludes every arm branch: all branches limited.
  tight = c;
  tight.joints[0].q_min = 1.0f;
  tight.joints[0].q_max = 1.1f;
  {
    const Model m = model_of(tight);
    const int n = armfw::solve_ik(m, target, q, s, &st);
    EXPECT_EQ(n, 8);
    EXPECT_EQ(st, IkStatus::kAllBranchesLimited);
  }
}

TEST(IkSingular, GridOfDegenerateAnglesNeverNaN) {
  for (const char* arm : {"puma560", "desktop6"}) {
    const Model m = model_of(sg::test::shipped_arm(arm));
    const double special[] = {0.0, 1e-13, -1e-9, M_PI / 2, -M_PI / 2, M_PI, -M_PI + 1e-12};
    int count = 0;
    for (double a : special)
      for (double b : special)
        for (double c : special) {
          const double q[kMaxJoints] = {a, b, c, b, a, c};
          const armfw::Pose<double> target = armfw::fk_tcp(m, q);
          IkSolution<double> s[kMaxIkSolutions];
          const int n = armfw::solve_ik(m, target, q, s);
          ASSERT_GE(n, 1) << arm;
          expect_exact(m, target, s, n, 1e-8);
          ++count;
        }
    EXPECT_EQ(count, 343);
  }
}

}  // namespace
