// Jerk-limited synchronised trajectories sampled at 1 kHz from random initial states.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/motion/joint_trajectory.hpp"

namespace {

using armfw::JointLimits;
using armfw::JointTrajectory;
constexpr int kN = 6;

template <class T>
struct Tol;
template <>
struct Tol<double> {
  static constexpr double kRel = 1e-6, kPos = 1e-9, kSync = 1e-6;
};
template <>
struct Tol<float> {
  static constexpr double kRel = 1e-4, kPos = 2e-5, kSync = 1e-3;
};

template <class T>
struct Case {
  T q0[kN], v0[kN], a0[kN], q1[kN];
  JointLimits<T> lim[kN];
};

// A start state the limits can absorb: |v0| <= V, |a0| <= A, and bringing a0 to zero with the
// jerk limit does not push the velocity past V.
template <class T>
Case<T> random_case(std::mt19937_64& rng, bool moving) {
  std::uniform_real_distribution<double> u(0, 1);
  Case<T> c;
  for (int i = 0; i < kN; ++i) {
    const double V = 0.5 + 2.5 * u(rng), A = 2 + 10 * u(rng), J = 20 + 100 * u(rng);
    c.lim[i] = {T(V), T(A), T(J)};
    c.q0[i] = T(-2 + 4 * u(rng));
    c.q1[i] = T(-2 + 4 * u(rng));
    if (u(rng) < 0.1) c.q1[i] = c.q0[i];  // some joints do not move
    double v = 0, a = 0;
    while (moving) {
      v = V * (2 * u(rng) - 1);
      a = A * (2 * u(rng) - 1);
      if (std::fabs(v + a * std::fabs(a) / (2 * J)) <= V) break;
    }
    c.v0[i] = T(v);
    c.a0[i] = T(a);
  }
  return c;
}

// Samples tr at 1 kHz and checks limits, continuity, arrival. Returns the number of samples.
template <class T>
long check_trajectory(const JointTrajectory<T>& tr, const Case<T>& c, T t_end_extra = 0) {
  const double dt = 1e-3, rel = Tol<T>::kRel;
  T q[kN], v[kN], a[kN], qp[kN], vp[kN], ap[kN];
  tr.sample(T(0), qp, vp, ap);
  for (int i = 0; i < kN; ++i) {
    EXPECT_NEAR(qp[i], c.q0[i], Tol<T>::kPos);
    EXPECT_NEAR(vp[i], c.v0[i], Tol<T>::kPos);
    EXPECT_NEAR(ap[i], c.a0[i], Tol<T>::kPos);
  }
  const double D = tr.duration();
  long samples = 0;
  for (int k = 1; k * dt <= D + t_end_extra + dt; ++k, ++samples) {
    tr.sample(T(k * dt), q, v, a);
    for (int i = 0; i < kN; ++i) {
      const double V = c.lim[i].v_max, A = c.lim[i].a_max, J = c.lim[i].j_max;
      EXPECT_LE(std::fabs(v[i]), V * (1 + rel)) << "joint " << i << " t " << k * dt;
      EXPECT_LE(std::fabs(a[i]), A * (1 + rel)) << "joint " << i << " t " << k * dt;
      // Piecewise-linear acceleration: a slope of at most J between samples.
      EXPECT_LE(std::fabs(a[i] - ap[i]), J * dt * (1 + rel) + 10 * Tol<T>::kPos)
          << "joint " << i << " t " << k * dt;
      EXPECT_LE(std::fabs(v[i] - vp[i]), A * dt * (1 + rel) + 10 * Tol<T>::kPos);
      EXPECT_LE(std::fabs(q[i] - qp[i]), V * dt * (1 + rel) + 10 * Tol<T>::kPos);
      qp[i] = q[i];
      vp[i] = v[i];
      ap[i] = a[i];
    }
    if (::testing::Test::HasFailure()) return samples;
  }
  tr.sample(T(D), q, v, a);
  for (int i = 0; i < kN; ++i) {
    EXPECT_NEAR(q[i], c.q1[i], Tol<T>::kPos) << "joint " << i;
    EXPECT_EQ(v[i], 0);
    EXPECT_EQ(a[i], 0);
  }
  return samples;
}

// Every joint that moves ends its own profile at the common duration.
template <class T>
void expect_synchronised(const JointTrajectory<T>& tr, const Case<T>& c) {
  for (int i = 0; i < kN; ++i) {
    const auto& P = tr.profile(i);
    for (int k = 0; k < 7; ++k) {
      EXPECT_GE(P.t[k + 1], P.t[k]);
      EXPECT_LE(std::fabs(P.jerk[k]), c.lim[i].j_max * (1 + Tol<T>::kRel));
    }
    const bool moves = std::fabs(c.q1[i] - c.q0[i]) > 1e-3 || c.v0[i] != 0 || c.a0[i] != 0;
    if (moves) {
      EXPECT_NEAR(P.t[7], tr.duration(), Tol<T>::kSync * (1 + tr.duration())) << "joint " << i;
    }
  }
}

template <class T>
void random_plans(bool moving, uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  long samples = 0;
  for (int n = 0; n < count; ++n) {
    const Case<T> c = random_case<T>(rng, moving);
    JointTrajectory<T> tr;
    ASSERT_TRUE(tr.plan(kN, c.q0, c.v0, c.a0, c.q1, c.lim));
    samples += check_trajectory(tr, c);
    expect_synchronised(tr, c);
    ASSERT_FALSE(::testing::Test::HasFailure()) << "plan " << n;
  }
  EXPECT_GT(samples, count * 100);
}

TEST(Scurve, RestToRestDouble) {
  random_plans<double>(false, 21, 500);
}
TEST(Scurve, FromMovingStatesDouble) {
  random_plans<double>(true, 22, 1500);
}
TEST(Scurve, FromMovingStatesFloat) {
  random_plans<float>(true, 23, 500);
}

// Many more starts, wider limits, checked at the segment boundaries (where the extremes of a
// piecewise-cubic profile lie): includes starts whose coasting velocity makes some durations
// unreachable, so the common duration has to grow past them.
template <class T>
void segment_checks(uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const double rel = Tol<T>::kRel;
  double worst_end = 0, worst_sync = 0;
  for (int n = 0; n < count; ++n) {
    Case<T> c;
    for (int i = 0; i < kN; ++i) {
      const double V = 0.2 + 3 * u(rng), A = 1 + 20 * u(rng), J = 5 + 200 * u(rng);
      c.lim[i] = {T(V), T(A), T(J)};
      c.q0[i] = T(-2 + 4 * u(rng));
      c.q1[i] = u(rng) < 0.2 ? c.q0[i] + T(1e-4 * u(rng)) : T(-2 + 4 * u(rng));
      double v, a;
      do {
        v = V * (2 * u(rng) - 1);
        a = A * (2 * u(rng) - 1);
      } while (std::fabs(v + a * std::fabs(a) / (2 * J)) > V);
      if (u(rng) < 0.3) v = a = 0;
      c.v0[i] = T(v);
      c.a0[i] = T(a);
    }
    JointTrajectory<T> tr;
    ASSERT_TRUE(tr.plan(kN, c.q0, c.v0, c.a0, c.q1, c.lim));
    for (int i = 0; i < kN; ++i) {
      const auto& P = tr.profile(i);
      for (int k = 0; k < 8; ++k) {
        ASSERT_LE(std::fabs(P.v[k]), c.lim[i].v_max * (1 + rel)) << "plan " << n;
        ASSERT_LE(std::fabs(P.a[k]), c.lim[i].a_max * (1 + rel)) << "plan " << n;
      }
      worst_end = std::max(worst_end, double(std::fabs(P.p[7] - c.q1[i])));
      const bool moves = std::fabs(c.q1[i] - c.q0[i]) > 1e-3 || c.v0[i] != 0 || c.a0[i] != 0;
      if (moves) worst_sync = std::max(worst_sync, double(std::fabs(P.t[7] - tr.duration())));
    }
  }
  EXPECT_LT(worst_end, Tol<T>::kPos);
  EXPECT_LT(worst_sync, Tol<T>::kSync);
}

TEST(Scurve, WideRangeStartsDouble) {
  segment_checks<double>(99, 20000);
}
TEST(Scurve, WideRangeStartsFloat) {
  segment_checks<float>(98, 20000);
}

TEST(Scurve, MinimumTimeMatchesClosedForm) {
  // Rest to rest, long move reaching v and a: T = D/V + V/A + A/J.
  const double q0 = 0, q1 = 3;
  JointLimits<double> lim{1.0, 4.0, 40.0};
  JointTrajectory<double> tr;
  ASSERT_TRUE(tr.plan(1, &q0, nullptr, nullptr, &q1, &lim));
  EXPECT_NEAR(tr.duration(), 3.0 / 1.0 + 1.0 / 4.0 + 4.0 / 40.0, 1e-9);
  // Short move, no acceleration or velocity plateau: T = 4 (D / (2 J))^(1/3).
  const double q2 = 0.01;
  ASSERT_TRUE(tr.plan(1, &q0, nullptr, nullptr, &q2, &lim));
  EXPECT_NEAR(tr.duration(), 4 * std::cbrt(0.01 / 80.0), 1e-9);
  // Half speed takes exactly twice as long.
  ASSERT_TRUE(tr.plan(1, &q0, nullptr, nullptr, &q1, &lim, 0.5));
  EXPECT_NEAR(tr.duration(), 2 * (3.0 + 0.25 + 0.1), 1e-9);
}

TEST(Scurve, RetargetMidMotionIsContinuous) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(0, 1);
  for (int n = 0; n < 300; ++n) {
    Case<double> c = random_case<double>(rng, false);
    JointTrajectory<double> first;
    ASSERT_TRUE(first.plan(kN, c.q0, c.v0, c.a0, c.q1, c.lim));
    const double t_switch = std::floor(first.duration() * u(rng) * 1000) / 1000;
    Case<double> c2 = c;
    first.sample(t_switch, c2.q0, c2.v0, c2.a0);
    for (int i = 0; i < kN; ++i) c2.q1[i] = -2 + 4 * u(rng);
    JointTrajectory<double> second;
    ASSERT_TRUE(second.plan(kN, c2.q0, c2.v0, c2.a0, c2.q1, c2.lim));
    // Across the switch: the last sample of the first and the first of the second differ by
    // no more than one millisecond of bounded jerk.
    double qa[kN], va[kN], aa[kN], qb[kN], vb[kN], ab[kN];
    first.sample(t_switch - 1e-3 < 0 ? 0 : t_switch - 1e-3, qa, va, aa);
    second.sample(t_switch - 1e-3 < 0 ? 0 : 1e-3, qb, vb, ab);
    for (int i = 0; i < kN; ++i) {
      const double h = t_switch - 1e-3 < 0 ? t_switch + 1e-3 : 2e-3;
      EXPECT_LE(std::fabs(ab[i] - aa[i]), c.lim[i].j_max * h * (1 + 1e-6));
      EXPECT_LE(std::fabs(vb[i] - va[i]), c.lim[i].a_max * h * (1 + 1e-6));
      EXPECT_LE(std::fabs(qb[i] - qa[i]), c.lim[i].v_max * h * (1 + 1e-6));
    }
    check_trajectory(second, c2);
    expect_synchronised(second, c2);
    ASSERT_FALSE(::testing::Test::HasFailure()) << "retarget " << n;
  }
}

TEST(Scurve, RefusesBadInput) {
  JointTrajectory<double> tr;
  const double q0[kN] = {}, q1[kN] = {1, 0, 0, 0, 0, 0};
  JointLimits<double> lim[kN];
  EXPECT_FALSE(tr.plan(0, q0, nullptr, nullptr, q1, lim));
  EXPECT_FALSE(tr.plan(7, q0, nullptr, nullptr, q1, lim));
  const double nan_q[kN] = {NAN, 0, 0, 0, 0, 0};
  EXPECT_FALSE(tr.plan(kN, nan_q, nullptr, nullptr, q1, lim));
  lim[2].j_max = 0;
  EXPECT_FALSE(tr.plan(kN, q0, nullptr, nullptr, q1, lim));
  lim[2].j_max = 1;
  ASSERT_TRUE(tr.plan(kN, q0, nullptr, nullptr, q0, lim));
  EXPECT_EQ(tr.duration(), 0);
}

}  // namespace
