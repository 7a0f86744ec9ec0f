// The grasp sequence end to end on the core: phases in order, the gripper, the poses reached.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "../kinematics/arm_files.hpp"
#include "core/motion/grasp_sequence.hpp"

namespace {

using armfw::GraspPhase;
using armfw::GraspRefusal;
using armfw::kMaxJoints;

template <class T>
armfw::Pose<T> pointing_down(T x, T y, T z) {
  armfw::Pose<T> p;
  p.R = armfw::to_matrix(armfw::Quat<T>{0, 1, 0, 0});
  p.p = {x, y, z};
  return p;
}

template <class T>
void grasp_and_place(double tol) {
  const armfw::ArmConfig cfg = sg::test::shipped_arm("desktop6");
  armfw::ArmModel<T> m;
  ASSERT_TRUE(m.load(cfg));
  armfw::GraspRequest<T> req;
  req.target = pointing_down<T>(T(0.20), T(0.05), T(0.05));
  req.approach = T(0.05);
  req.retreat = T(0.06);
  req.has_place = true;
  req.place = pointing_down<T>(T(0.10), T(-0.20), T(0.08));
  const T home[kMaxJoints] = {0, 0, 0, 0, 0, 0};
  armfw::GraspSequence<T> g;
  ASSERT_EQ(g.start(m, cfg, home, req), GraspRefusal::kNone);
  EXPECT_EQ(g.phase(), GraspPhase::kToPregrasp);

  std::vector<GraspPhase> phases{GraspPhase::kToPregrasp};
  T q[kMaxJoints], qd[kMaxJoints], q_last[kMaxJoints];
  bool closed = false;
  GraspPhase ph = GraspPhase::kToPregrasp;
  const armfw::Pose<T> pre = armfw::GraspSequence<T>::offset(req.target, req.approach);
  const armfw::Pose<T> ret = armfw::GraspSequence<T>::offset(req.target, req.retreat);
  double max_line_dev = 0;
  int ticks = 0;
  for (; ticks < 120000 && ph != GraspPhase::kDone; ++ticks) {
    const GraspPhase before = ph;
    ph = g.tick(T(1e-3), q, qd, &closed);
    ASSERT_NE(ph, GraspPhase::kNone) << "fault at tick " << ticks;
    for (int i = 0; i < kMaxJoints; ++i) ASSERT_TRUE(std::isfinite(q[i]));
    const armfw::Pose<T> tcp = armfw::fk_tcp(m, q);
    if (ph != before) {
      phases.push_back(ph);
      // Where each phase change happens.
      if (ph == GraspPhase::kApproach) {
        EXPECT_LT(norm(tcp.p - pre.p), tol);
      }
      if (ph == GraspPhase::kGrip) {
        EXPECT_LT(norm(tcp.p - req.target.p), tol);
        EXPECT_LT(armfw::rotation_distance(tcp.R, req.target.R), tol);
      }
      if (ph == GraspPhase::kToPlace) {
        EXPECT_LT(norm(tcp.p - ret.p), tol);
      }
    }
    if (ph == GraspPhase::kApproach || ph == GraspPhase::kRetreat) {
      // Both lines run along the target's z axis through the target.
      const armfw::Vec3<T> d = tcp.p - req.target.p;
      const armfw::Vec3<T> z{req.target.R.m[0][2], req.target.R.m[1][2], req.target.R.m[2][2]};
      const armfw::Vec3<T> off = d - dot(d, z) * z;
      max_line_dev = std::max(max_line_dev, double(norm(off)));
    }
    const bool expect_closed =
        ph == GraspPhase::kGrip || ph == GraspPhase::kRetreat || ph == GraspPhase::kToPlace;
    EXPECT_EQ(closed, expect_closed) << "phase " << int(ph);
    for (int i = 0; i < kMaxJoints; ++i) q_last[i] = q[i];
  }
  const std::vector<GraspPhase> want{
      GraspPhase::kToPregrasp, GraspPhase::kApproach, GraspPhase::kGrip, GraspPhase::kRetreat,
      GraspPhase::kToPlace,    GraspPhase::kRelease,  GraspPhase::kDone};
  EXPECT_EQ(phases, want);
  EXPECT_LT(max_line_dev, 1e-4);
  const armfw::Pose<T> end = armfw::fk_tcp(m, q_last);
  EXPECT_LT(norm(end.p - req.place.p), tol);
  EXPECT_FALSE(closed);
  EXPECT_FALSE(g.active());
}

TEST(GraspSequence, GraspAndPlaceDouble) {
  grasp_and_place<double>(1e-9);
}
TEST(GraspSequence, GraspAndPlaceFloat) {
  grasp_and_place<float>(1e-4);
}

TEST(GraspSequence, WithoutPlaceEndsAfterRetreatHolding) {
  const armfw::ArmConfig cfg = sg::test::shipped_arm("desktop6");
  armfw::ArmModel<double> m;
  ASSERT_TRUE(m.load(cfg));
  armfw::GraspRequest<double> req;
  req.target = pointing_down(0.18, -0.08, 0.06);
  const double home[kMaxJoints] = {};
  armfw::GraspSequence<double> g;
  ASSERT_EQ(g.start(m, cfg, home, req), GraspRefusal::kNone);
  double q[kMaxJoints], qd[kMaxJoints];
  bool closed = false;
  GraspPhase ph = g.phase(), last = ph;
  int changes = 0;
  for (int t = 0; t < 60000 && ph != GraspPhase::kDone; ++t) {
    ph = g.tick(1e-3, q, qd, &closed);
    if (ph != last) ++changes;
    last = ph;
  }
  EXPECT_EQ(ph, GraspPhase::kDone);
  EXPECT_EQ(changes, 4);  // approach, grip, retreat, done
  EXPECT_TRUE(closed);
}

TEST(GraspSequence, RefusesBeforeMoving) {
  const armfw::ArmConfig cfg = sg::test::shipped_arm("desktop6");
  armfw::ArmModel<double> m;
  ASSERT_TRUE(m.load(cfg));
  const double home[kMaxJoints] = {};
  armfw::GraspSequence<double> g;
  armfw::GraspRequest<double> req;
  req.target = pointing_down(0.6, 0.0, 0.05);
  EXPECT_EQ(g.start(m, cfg, home, req), GraspRefusal::kUnreachable);
  EXPECT_EQ(g.phase(), GraspPhase::kNone);
  double q[kMaxJoints], qd[kMaxJoints];
  bool closed = true;
  EXPECT_EQ(g.tick(1e-3, q, qd, &closed), GraspPhase::kNone);
  for (int i = 0; i < kMaxJoints; ++i) EXPECT_EQ(q[i], 0.0);
  req.target = pointing_down(0.2, 0.0, 0.05);
  req.approach = -0.01;
  EXPECT_EQ(g.start(m, cfg, home, req), GraspRefusal::kMalformed);
  // Reachable grasp, unreachable place.
  req.approach = 0.05;
  req.has_place = true;
  req.place = pointing_down(0.0, 0.0, 0.9);
  EXPECT_EQ(g.start(m, cfg, home, req), GraspRefusal::kUnreachable);
  // Approach line whose wrist centre crosses the base axis (tool z along base +x, the
  // pre-grasp on the far side of the axis): refused as a singular path. Wide limits, so only
  // the singularity can be the reason.
  armfw::ArmConfig wide = cfg;
  for (auto& j : wide.joints) {
    j.q_min = -3.5f;
    j.q_max = 3.5f;
  }
  armfw::ArmModel<double> mw;
  ASSERT_TRUE(mw.load(wide));
  armfw::GraspRequest<double> across;
  across.target = pointing_down(0.16, 0.0, 0.20);
  across.target.R =
      armfw::to_matrix(armfw::Quat<double>{0.7071067811865476, 0, 0.7071067811865476, 0});
  across.approach = 0.12;
  EXPECT_EQ(g.start(mw, wide, home, across), GraspRefusal::kSingularPath);
  EXPECT_EQ(g.phase(), GraspPhase::kNone);
}

// The check spread over ticks (begin() + check(k), what the firmware runs) reaches the same
// verdict and plans the same motion, bit for bit, as start() in one call, for any slice size;
// the refusal of a grasp whose retreat leaves the workspace comes from the same walk.
TEST(GraspSequence, CheckInSlicesEqualsTheCheckInOneCall) {
  const armfw::ArmConfig cfg = sg::test::shipped_arm("desktop6");
  armfw::ArmModel<float> m;
  ASSERT_TRUE(m.load(cfg));
  const float home[kMaxJoints] = {0, 0, 0, 0, 0, 0};
  for (int variant = 0; variant < 3; ++variant) {
    armfw::GraspRequest<float> req;
    req.target = pointing_down(0.20f, 0.05f, 0.05f);
    req.has_place = variant == 1;
    req.place = pointing_down(0.10f, -0.20f, 0.08f);
    if (variant == 2) req.retreat = 0.5f;  // out of reach: refused by the retreat walk
    armfw::GraspSequence<float> one;
    const GraspRefusal want = one.start(m, cfg, home, req);
    EXPECT_EQ(want, variant == 2 ? GraspRefusal::kUnreachable : GraspRefusal::kNone);
    for (int k : {1, 3, 4, 8, 128}) {
      armfw::GraspSequence<float> sliced;
      GraspRefusal r = sliced.begin(m, cfg, home, req);
      int calls = 0;
      while (r == GraspRefusal::kChecking) {
        EXPECT_TRUE(sliced.checking());
        EXPECT_EQ(sliced.phase(), GraspPhase::kNone) << "nothing may run before the verdict";
        r = sliced.check(k);
        ++calls;
      }
      ASSERT_EQ(r, want) << "slices of " << k;
      EXPECT_FALSE(sliced.checking());
      if (want != GraspRefusal::kNone) continue;
      EXPECT_GE(calls, 2 * (128 / k));
      float qa[kMaxJoints], qb[kMaxJoints], va[kMaxJoints], vb[kMaxJoints];
      bool ca = false, cb = false;
      GraspPhase pa = GraspPhase::kToPregrasp, pb = pa;
      armfw::GraspSequence<float> ref = one;
      for (int t = 0; t < 60000 && pa != GraspPhase::kDone; ++t) {
        pa = ref.tick(1e-3f, qa, va, &ca);
        pb = sliced.tick(1e-3f, qb, vb, &cb);
        ASSERT_EQ(pa, pb) << "tick " << t;
        ASSERT_EQ(ca, cb);
        for (int i = 0; i < kMaxJoints; ++i) ASSERT_EQ(qa[i], qb[i]) << "tick " << t;
      }
      EXPECT_EQ(pa, GraspPhase::kDone);
    }
  }
}

TEST(GraspSequence, ACancelledCheckLeavesTheSequenceIdle) {
  const armfw::ArmConfig cfg = sg::test::shipped_arm("desktop6");
  armfw::ArmModel<float> m;
  ASSERT_TRUE(m.load(cfg));
  const float home[kMaxJoints] = {0, 0, 0, 0, 0, 0};
  armfw::GraspRequest<float> req;
  req.target = pointing_down(0.20f, 0.05f, 0.05f);
  armfw::GraspSequence<float> g;
  ASSERT_EQ(g.begin(m, cfg, home, req), GraspRefusal::kChecking);
  ASSERT_EQ(g.check(4), GraspRefusal::kChecking);
  g.cancel();
  EXPECT_FALSE(g.checking());
  EXPECT_FALSE(g.active());
  EXPECT_EQ(g.check(4), GraspRefusal::kMalformed);  // nothing to check any more
  float q[kMaxJoints], qd[kMaxJoints];
  bool closed = false;
  EXPECT_EQ(g.tick(1e-3f, q, qd, &closed), GraspPhase::kNone);
}

}  // namespace
