// Time-synchronised joint trajectory: every joint leaves its current state and arrives at its
// target, at rest, at the same instant, within its velocity/acceleration limits.
//
//   armfw::JointTrajectory<float> tr;
//   armfw::JointLimits<float> lim[6] = ...;
//   if (tr.plan(n, q0, v0, a0, q1, lim, speed_scale)) { tr.sample(t, q, v, a); tr.duration(); }
//
// First cut: per-joint trapezoidal velocity profile from rest, all joints stretched to the
// slowest one's duration. (Jerk-limited S-curves replace it; the API stays.)
#pragma once

#include <cmath>

#include "core/arm_config.hpp"

namespace armfw {

template <class T>
struct JointLimits {
  T v_max = 1, a_max = 1, j_max = 1;
};

template <class T>
class JointTrajectory {
 public:
  // Plans from (q0, v0, a0) to q1 at rest. v0/a0 may be null (= at rest). Returns false when
  // the inputs are not finite or a limit is not positive.
  bool plan(int n, const T* q0, const T* v0, const T* a0, const T* q1, const JointLimits<T>* lim,
            T speed_scale = T(1)) {
    (void)v0;
    (void)a0;
    if (n < 1 || n > kMaxJoints) return false;
    if (!(speed_scale > T(0)) || speed_scale > T(1)) speed_scale = T(1);
    n_ = n;
    T tmax = 0;
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(q0[i]) || !std::isfinite(q1[i])) return false;
      if (!(lim[i].v_max > 0) || !(lim[i].a_max > 0)) return false;
      q0_[i] = q0[i];
      dq_[i] = q1[i] - q0[i];
      const T v = lim[i].v_max * speed_scale, a = lim[i].a_max * speed_scale;
      const T d = std::fabs(dq_[i]);
      // Triangle if the cruise speed is never reached, trapezoid otherwise.
      const T t = (d * a < v * v) ? T(2) * std::sqrt(d / a) : d / v + v / a;
      if (t > tmax) tmax = t;
    }
    duration_ = tmax;
    // Each joint accelerates for a fraction f_[i] of the common duration: the smallest fraction
    // that keeps both its acceleration and its peak velocity within limits.
    for (int i = 0; i < n; ++i) {
      const T v = lim[i].v_max * speed_scale, a = lim[i].a_max * speed_scale;
      const T d = std::fabs(dq_[i]);
      f_[i] = T(0.25);
      if (d <= T(0) || duration_ <= T(0)) continue;
      // With accel fraction f: peak v = d / (D (1 - f)), accel = v / (f D). Need both in limits.
      // Solve for the largest f in (0, 0.5] that keeps accel <= a, then check v.
      const T D = duration_;
      // a_req(f) = d / (D^2 f (1 - f)) is decreasing in f on (0, 0.5].
      T fa = T(0.5);
      const T disc = T(1) - T(4) * d / (a * D * D);
      if (disc > T(0)) fa = (T(1) - std::sqrt(disc)) / T(2);
      // v_req(f) = d / (D (1 - f)) grows with f, so the smallest admissible f also gives the
      // lowest peak velocity; for the joint that set D it is exactly its own limit.
      (void)v;
      T f = fa;
      if (f > T(0.5)) f = T(0.5);
      if (f < T(1e-6)) f = T(1e-6);
      f_[i] = f;
    }
    return true;
  }

  T duration() const { return duration_; }
  int joints() const { return n_; }

  // State at time t (clamped to [0, duration]).
  void sample(T t, T* q, T* v, T* a) const {
    const T D = duration_;
    for (int i = 0; i < n_; ++i) {
      if (D <= T(0)) {
        q[i] = q0_[i] + dq_[i];
        if (v) v[i] = 0;
        if (a) a[i] = 0;
        continue;
      }
      const T tc = t < T(0) ? T(0) : (t > D ? D : t);
      const T ta = f_[i] * D;
      const T vp = dq_[i] / (D - ta);  // peak velocity (signed)
      const T ac = vp / ta;
      T s, vs, as;
      if (tc < ta) {
        s = T(0.5) * ac * tc * tc;
        vs = ac * tc;
        as = ac;
      } else if (tc < D - ta) {
        s = T(0.5) * ac * ta * ta + vp * (tc - ta);
        vs = vp;
        as = 0;
      } else {
        const T r = D - tc;
        s = dq_[i] - T(0.5) * ac * r * r;
        vs = ac * r;
        as = -ac;
      }
      q[i] = q0_[i] + s;
      if (v) v[i] = vs;
      if (a) a[i] = as;
    }
  }

 private:
  int n_ = 0;
  T q0_[kMaxJoints] = {};
  T dq_[kMaxJoints] = {};
  T duration_ = 0;
  T f_[kMaxJoints] = {};
};

}  // namespace armfw
