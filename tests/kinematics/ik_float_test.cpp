// The IK in float, as the MCU runs it: its atan2 (a minimax polynomial, not libm's) against
// atan2 in double, and every branch against the same IK in double on random reachable poses.
//
// The bounds are what the solver before the speed work (libm atan2f, the general D-H rotation
// products; commit de33a6f) measured on the same samples, with a little room: the float IK
// must be as accurate as it was, not merely within the round-trip test's 1e-4.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>

#include "arm_files.hpp"
#include "core/kinematics/inverse.hpp"

namespace {

using armfw::kMaxJoints;

TEST(IkAtan2, AsAccurateAsLibmAtan2f) {
  double worst = 0, worst_libm = 0;
  float wy = 0, wx = 0;
  auto check = [&](float y, float x) {
    const double ref = std::atan2(double(y), double(x));
    const float got = armfw::detail::ik_atan2(y, x);
    ASSERT_TRUE(got >= -3.14159275f && got <= 3.14159275f) << y << ", " << x;
    const double e = std::fabs(double(got) - ref);
    if (e > worst) {
      worst = e;
      wy = y;
      wx = x;
    }
    worst_libm = std::max(worst_libm, std::fabs(double(std::atan2(y, x)) - ref));
  };
  // Every 97th float ratio in [2^-24, 1], in all octants.
  for (uint32_t b = 0x33800000u; b <= 0x3f800000u; b += 97) {
    float t;
    std::memcpy(&t, &b, 4);
    check(t, 1);
    check(1, t);
    check(t, -1);
    check(-1, t);
    check(-t, -1);
    check(-1, -t);
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int k = 0; k < 2000000; ++k) check(u(rng), u(rng));
  std::printf("ik_atan2: worst |error| %.3g rad at (%.9g, %.9g); libm atan2f %.3g rad\n", worst, wy,
              wx, worst_libm);
  EXPECT_LE(worst, 2.5e-7);
  // The axes and the origin as libm has them (y = -0 is taken as +0).
  EXPECT_EQ(armfw::detail::ik_atan2(0.0f, 1.0f), 0.0f);
  EXPECT_FLOAT_EQ(armfw::detail::ik_atan2(1.0f, 0.0f), 1.57079633f);
  EXPECT_FLOAT_EQ(armfw::detail::ik_atan2(-1.0f, 0.0f), -1.57079633f);
  EXPECT_FLOAT_EQ(armfw::detail::ik_atan2(0.0f, -1.0f), 3.14159265f);
  EXPECT_EQ(armfw::detail::ik_atan2(0.0f, 0.0f), 0.0f);
  EXPECT_FLOAT_EQ(armfw::detail::ik_atan2(0.0f, -0.0f), 3.14159265f);
  EXPECT_TRUE(std::isnan(armfw::detail::ik_atan2(std::nanf(""), 1.0f)));
}

struct Stats {
  double sum = 0, worst = 0;
  long n = 0;
  void add(double v) {
    sum += v;
    worst = std::max(worst, v);
    ++n;
  }
  double mean() const { return n ? sum / double(n) : 0; }
};

struct Bounds {
  double pos_mean, pos_max, rot_mean, rot_max, joint_mean, joint_max;
};

// FK in double of every float solution against the (float) target, and the float solution
// against the double IK's solution of the same branch for the same target.
void float_against_double(const char* arm, const Bounds& b) {
  const armfw::ArmConfig cfg = sg::test::shipped_arm(arm);
  armfw::ArmModel<float> mf;
  armfw::ArmModel<double> md;
  ASSERT_TRUE(mf.load(cfg));
  ASSERT_TRUE(md.load(cfg));
  std::mt19937_64 rng(42);
  Stats pos, rot, joint[kMaxJoints], joint_all;
  for (int k = 0; k < 100000; ++k) {
    double qd[kMaxJoints];
    sg::test::random_joints(cfg, rng, qd);
    float q[kMaxJoints];
    for (int i = 0; i < kMaxJoints; ++i) q[i] = float(qd[i]);
    const armfw::Pose<float> t = armfw::fk_tcp(mf, q);
    armfw::Pose<double> td;
    for (int r = 0; r < 3; ++r) {
      td.p[r] = t.p[r];
      for (int c = 0; c < 3; ++c) td.R.m[r][c] = t.R.m[r][c];
    }
    double seed[kMaxJoints];
    for (int i = 0; i < kMaxJoints; ++i) seed[i] = q[i];
    armfw::IkSolution<float> sf[armfw::kMaxIkSolutions];
    armfw::IkSolution<double> sd[armfw::kMaxIkSolutions];
    const int nf = armfw::solve_ik(mf, t, q, sf);
    const int nd = armfw::solve_ik(md, td, seed, sd);
    ASSERT_GE(nf, 1);
    for (int s = 0; s < nf; ++s) {
      double qs[kMaxJoints];
      for (int i = 0; i < kMaxJoints; ++i) qs[i] = sf[s].q[i];
      const armfw::Pose<double> got = armfw::fk_tcp(md, qs);
      pos.add(armfw::norm(got.p - td.p));
      rot.add(armfw::rotation_distance(got.R, td.R));
      for (int j = 0; j < nd; ++j) {
        const armfw::IkSolution<double>& d = sd[j];
        // Away from the singularities, where joint angles are well conditioned.
        if (d.branch != sf[s].branch || d.wrist_sin < 0.05 || d.elbow_sin < 0.05 ||
            d.shoulder_r < 0.01)
          continue;
        for (int i = 0; i < kMaxJoints; ++i) {
          const double e = sg::test::wrapped_diff(qs[i], d.q[i]);
          joint[i].add(e);
          joint_all.add(e);
        }
      }
    }
  }
  std::printf("%s float vs double: FK position mean %.3g max %.3g m, rotation mean %.3g max %.3g "
              "rad; joints mean %.3g max %.3g rad (%ld compared)\n",
              arm, pos.mean(), pos.worst, rot.mean(), rot.worst, joint_all.mean(), joint_all.worst,
              joint_all.n);
  EXPECT_LE(pos.mean(), b.pos_mean) << arm;
  EXPECT_LE(pos.worst, b.pos_max) << arm;
  EXPECT_LE(rot.mean(), b.rot_mean) << arm;
  EXPECT_LE(rot.worst, b.rot_max) << arm;
  EXPECT_GT(joint_all.n, 100000) << arm;
  for (int i = 0; i < kMaxJoints; ++i) EXPECT_LE(joint[i].mean(), b.joint_mean) << arm << " q" << i + 1;
  EXPECT_LE(joint_all.worst, b.joint_max) << arm;
}

// The old solver (de33a6f) on these samples: puma560 FK position mean 8.33e-8 / max 4.95e-7 m,
// rotation mean 2.34e-7 / max 1.07e-6 rad, joints mean 1.72e-7 / max 5.18e-5 rad; desktop6
// 3.69e-8 / 2.21e-7 m, 2.40e-7 / 1.06e-6 rad, 2.10e-7 / 8.63e-5 rad. This one: 8.46e-8 /
// 4.89e-7, 2.34e-7 / 1.10e-6, 1.72e-7 / 5.18e-5; 3.68e-8 / 2.21e-7, 2.42e-7 / 1.07e-6,
// 2.00e-7 / 8.63e-5 (the same within float rounding).
TEST(IkFloat, Puma560AgreesWithDouble) {
  float_against_double("puma560", {1.0e-7, 7.5e-7, 2.8e-7, 1.6e-6, 3.5e-7, 1.5e-4});
}
TEST(IkFloat, Desktop6AgreesWithDouble) {
  float_against_double("desktop6", {4.5e-8, 3.5e-7, 2.9e-7, 1.8e-6, 4.0e-7, 1.5e-4});
}

}  // namespace
