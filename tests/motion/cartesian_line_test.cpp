// Straight-line TCP motion: deviation from the line, joint limits, refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "../kinematics/arm_files.hpp"
#include "core/motion/cartesian_line.hpp"

namespace {

using armfw::kMaxJoints;

template <class T>
armfw::Pose<T> pointing_down(T x, T y, T z) {
  armfw::Pose<T> p;
  p.R = armfw::to_matrix(armfw::Quat<T>{0, 1, 0, 0});  // tool z along base -z
  p.p = {x, y, z};
  return p;
}

// Distance of x from the segment a-b.
template <class T>
double segment_distance(const armfw::Vec3<T>& a, const armfw::Vec3<T>& b, const armfw::Vec3<T>& x) {
  const armfw::Vec3<double> A{a.x, a.y, a.z}, B{b.x, b.y, b.z}, X{x.x, x.y, x.z};
  const armfw::Vec3<double> ab = B - A;
  const double l2 = dot(ab, ab);
  double s = l2 > 0 ? dot(X - A, ab) / l2 : 0;
  s = std::clamp(s, 0.0, 1.0);
  return norm(X - (A + s * ab));
}

struct LineRun {
  double max_dev = 0, max_rot_dev = 0, max_speed_ratio = 0, end_pos = 0;
  int steps = 0;
};

template <class T>
LineRun run_line(const armfw::ArmModel<T>& m, armfw::CartesianLine<T>& line, const T* q0,
                 const armfw::Pose<T>& goal) {
  LineRun r;
  const armfw::Pose<T> start = armfw::fk_tcp(m, q0);
  T q[kMaxJoints], qd[kMaxJoints], qp[kMaxJoints];
  std::copy(q0, q0 + kMaxJoints, qp);
  const T dt = T(1e-3);
  bool moving = true;
  while (moving && r.steps < 100000) {
    moving = line.tick(dt, q, qd);
    ++r.steps;
    const armfw::Pose<T> tcp = armfw::fk_tcp(m, q);
    r.max_dev = std::max(r.max_dev, segment_distance(start.p, goal.p, tcp.p));
    r.max_rot_dev = std::max(r.max_rot_dev,
                             double(armfw::rotation_distance(tcp.R, line.pose_at(line.s_now()).R)));
    for (int i = 0; i < kMaxJoints; ++i)
      r.max_speed_ratio =
          std::max(r.max_speed_ratio, double(std::fabs(q[i] - qp[i]) / dt / m.v_max[i]));
    std::copy(q, q + kMaxJoints, qp);
  }
  EXPECT_EQ(line.status(), armfw::LineStatus::kOk);
  r.end_pos = norm(armfw::fk_tcp(m, q).p - goal.p);
  return r;
}

template <class T>
void line_deviation(double dev_tol, double end_tol) {
  const armfw::ArmConfig cfg = sg::test::shipped_arm("desktop6");
  armfw::ArmModel<T> m;
  ASSERT_TRUE(m.load(cfg));
  const T q0[kMaxJoints] = {T(0.3), T(0.4), T(-0.5), T(0.2), T(0.8), T(0.1)};
  armfw::Pose<T> goal = armfw::fk_tcp(m, q0);
  goal.p = goal.p + armfw::Vec3<T>{T(0.05), T(-0.03), T(-0.04)};
  goal.R = goal.R * armfw::to_matrix(armfw::Quat<T>{T(0.98), T(0.1), T(-0.12), T(0.05)});
  armfw::CartesianLine<T> line;
  ASSERT_EQ(line.plan(m, q0, goal), armfw::LineStatus::kOk);
  EXPECT_GT(line.duration(), 0.5);
  const LineRun r = run_line(m, line, q0, goal);
  EXPECT_LE(r.max_dev, dev_tol);
  EXPECT_LE(r.max_rot_dev, dev_tol);
  EXPECT_LE(r.max_speed_ratio, 1.0);
  EXPECT_LE(r.end_pos, end_tol);
  EXPECT_NEAR(r.steps, line.duration() * 1000, 2);
}

TEST(CartesianLine, DeviationDouble) {
  line_deviation<double>(1e-9, 1e-9);
}
TEST(CartesianLine, DeviationFloat) {
  line_deviation<float>(1e-4, 1e-4);
}

TEST(CartesianLine, RandomLinesStayOnTheLineAndWithinSpeed) {
  const armfw::ArmConfig cfg = sg::test::shipped_arm("desktop6");
  armfw::ArmModel<double> m;
  ASSERT_TRUE(m.load(cfg));
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u(-1, 1);
  int ok = 0, refused = 0;
  for (int n = 0; n < 60; ++n) {
    double q0[kMaxJoints];
    for (int i = 0; i < kMaxJoints; ++i) q0[i] = 1.2 * u(rng);
    armfw::Pose<double> goal = armfw::fk_tcp(m, q0);
    goal.p = goal.p + armfw::Vec3<double>{0.08 * u(rng), 0.08 * u(rng), 0.08 * u(rng)};
    goal.R =
        goal.R * armfw::to_matrix(armfw::Quat<double>{1, 0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng)});
    armfw::CartesianLine<double> line;
    const armfw::LineStatus st = line.plan(m, q0, goal);
    if (st != armfw::LineStatus::kOk) {
      ++refused;
      continue;
    }
    ++ok;
    const LineRun r = run_line(m, line, q0, goal);
    EXPECT_LE(r.max_dev, 1e-4) << "line " << n;  // 0.1 mm
    EXPECT_LE(r.max_speed_ratio, 1.0) << "line " << n;
    EXPECT_LE(r.end_pos, 1e-9) << "line " << n;
  }
  EXPECT_GE(ok, 20) << refused << " refused";
}

TEST(CartesianLine, RefusesBeforeMoving) {
  const armfw::ArmConfig cfg = sg::test::shipped_arm("desktop6");
  armfw::ArmModel<double> m;
  ASSERT_TRUE(m.load(cfg));
  armfw::CartesianLine<double> line;
  double q[kMaxJoints], qd[kMaxJoints];
  // Through the base axis (shoulder singularity of this arm, d2 + d3 = 0).
  const double tool = m.link[5].d + m.tool.p.z;
  double q0[kMaxJoints];
  ASSERT_EQ(armfw::ik_nearest(m, pointing_down(0.12, 0.0, 0.20 - tool),
                              static_cast<const double*>(nullptr), q0),
            armfw::IkStatus::kOk);
  EXPECT_EQ(line.plan(m, q0, pointing_down(-0.12, 0.0, 0.20 - tool)), armfw::LineStatus::kSingular);
  EXPECT_FALSE(line.tick(1e-3, q, qd));
  for (int i = 0; i < kMaxJoints; ++i) EXPECT_EQ(q[i], q0[i]);
  // Out of the workspace.
  EXPECT_EQ(line.plan(m, q0, pointing_down(0.6, 0.0, 0.1)), armfw::LineStatus::kUnreachable);
  // Ending with the wrist aligned (q5 = 0).
  const double qs[kMaxJoints] = {0.3, 0.4, -0.5, 0.2, 0.0, 0.1};
  const double qa[kMaxJoints] = {0.3, 0.4, -0.5, 0.2, 0.6, 0.1};
  EXPECT_EQ(line.plan(m, qa, armfw::fk_tcp(m, qs)), armfw::LineStatus::kSingular);
  // Non-finite goal.
  armfw::Pose<double> bad = armfw::fk_tcp(m, qa);
  bad.p.y = NAN;
  EXPECT_EQ(line.plan(m, qa, bad), armfw::LineStatus::kBadInput);
}

}  // namespace

namespace {

// The walk in slices (plan_begin, plan_steps(k), plan_end) is the walk of plan(): the same
// verdict, duration and goal joints, and the same motion; pose_at() with its slerp constants
// worked out once is slerp() exactly.
TEST(CartesianLine, WalkInSlicesEqualsPlan) {
  const armfw::ArmConfig cfg = sg::test::shipped_arm("desktop6");
  armfw::ArmModel<float> m;
  ASSERT_TRUE(m.load(cfg));
  const float q0[kMaxJoints] = {0.2f, 0.4f, -0.5f, 0.3f, 0.8f, -0.2f};
  const armfw::Pose<float> start = armfw::fk_tcp(m, q0);
  armfw::Pose<float> goals[3] = {start, start, start};
  goals[0].p = start.p + armfw::Vec3<float>{0.02f, -0.03f, -0.04f};
  goals[1].R = armfw::to_matrix(armfw::Quat<float>{0.96f, 0.2f, -0.1f, 0.15f}) * start.R;
  goals[2].p = start.p + armfw::Vec3<float>{0.4f, 0, 0};  // leaves the workspace
  for (const armfw::Pose<float>& goal : goals) {
    armfw::CartesianLine<float> one;
    const armfw::LineStatus want = one.plan(m, q0, goal);
    for (int s = 0; s <= 16; ++s) {
      const float u = float(s) / 16;
      const armfw::Quat<float> a = armfw::to_quat(start.R), b = armfw::to_quat(goal.R);
      const armfw::Mat3<float> ref = armfw::to_matrix(armfw::slerp(a, b, u));
      const armfw::Mat3<float> got = one.pose_at(u).R;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) ASSERT_EQ(got.m[i][j], ref.m[i][j]) << "s " << u;
    }
    for (int k : {1, 4, 7, 128}) {
      armfw::CartesianLine<float> sliced;
      armfw::LineStatus st = sliced.plan_begin(m, q0, goal);
      ASSERT_EQ(st, armfw::LineStatus::kOk);
      int calls = 0;
      while (sliced.plan_steps(k)) ++calls;
      st = sliced.plan_end();
      ASSERT_EQ(st, want) << "slices of " << k;
      if (want != armfw::LineStatus::kOk) continue;
      // The first point solves every branch (kFullSolveCost), the others track one.
      const int full = armfw::CartesianLine<float>::kFullSolveCost;
      const int first = k >= full ? k - full + 1 : 1;  // points of the first call
      EXPECT_EQ(calls, (128 - first + k - 1) / k);
      EXPECT_EQ(sliced.duration(), one.duration());
      for (int i = 0; i < kMaxJoints; ++i)
        EXPECT_EQ(sliced.goal_joints()[i], one.goal_joints()[i]);
      float qa[kMaxJoints], qb[kMaxJoints], va[kMaxJoints], vb[kMaxJoints];
      armfw::CartesianLine<float> a = one;
      bool more = true;
      for (int t = 0; more && t < 100000; ++t) {
        more = a.tick(1e-3f, qa, va);
        ASSERT_EQ(sliced.tick(1e-3f, qb, vb), more);
        for (int i = 0; i < kMaxJoints; ++i) ASSERT_EQ(qa[i], qb[i]);
      }
    }
  }
  // plan_end() before the walk is over refuses.
  armfw::CartesianLine<float> early;
  ASSERT_EQ(early.plan_begin(m, q0, goals[0]), armfw::LineStatus::kOk);
  early.plan_steps(3);
  EXPECT_EQ(early.plan_end(), armfw::LineStatus::kBadInput);
}

}  // namespace
