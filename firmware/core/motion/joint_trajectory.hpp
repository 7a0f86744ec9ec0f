// Time-synchronised, jerk-limited joint trajectory: every joint leaves its current state
// (position, velocity, acceleration) and arrives at its target, at rest, at the same instant,
// within its velocity, acceleration and jerk limits (7-segment S-curve per joint).
//
//   armfw::JointTrajectory<float> tr;
//   armfw::JointLimits<float> lim[6] = ...;
//   if (tr.plan(n, q0, v0, a0, q1, lim, speed_scale)) { tr.sample(t, q, v, a); tr.duration(); }
//
// Each joint's profile: jerk segments that take (v0, a0) to a peak velocity vp with zero
// acceleration (3 segments: +-J, 0, -+J, the middle one at +-A), a cruise at vp, and 3 segments
// back to rest. The slowest joint's minimum time sets the duration; every other joint lowers
// its peak velocity until its profile lasts exactly as long, so all arrive together. A new
// target can be planned from a sampled mid-motion state: position, velocity and acceleration
// stay continuous. speed_scale in (0, 1] slows time uniformly (v * s, a * s^2, j * s^3).
//
// Limits are respected whenever the start state allows it: a start with |a0| > a_max keeps
// its acceleration until the jerk can bring it down, and a start whose velocity cannot avoid
// passing v_max overshoots it only as long as the jerk limit forces.
#pragma once

#include <cmath>

#include "core/arm_config.hpp"

namespace armfw {

template <class T>
struct JointLimits {
  T v_max = 1, a_max = 1, j_max = 1;
};

// One joint's 7 segments: start time, jerk, and the state at each segment start.
template <class T>
struct ScurveProfile {
  static constexpr int kSegments = 7;
  T t[kSegments + 1] = {};  // t[0] = 0 ... t[7] = end of motion
  T jerk[kSegments] = {};
  T p[kSegments + 1] = {}, v[kSegments + 1] = {}, a[kSegments + 1] = {};
  T target = 0;
};

namespace scurve {

// Durations and jerks of a velocity change (v0, a0) -> (vt, 0) under |a| <= A, |j| <= J.
template <class T>
void velocity_change(T v0, T a0, T vt, T A, T J, T dur[3], T jerk[3]) {
  const T v_coast = v0 + a0 * std::fabs(a0) / (2 * J);  // velocity if a is brought to 0 now
  const T s = vt >= v_coast ? T(1) : T(-1);
  const T w0 = s * v0, b0 = s * a0, wt = s * vt;
  T ap2 = J * (wt - w0) + b0 * b0 / 2;
  T ap = ap2 > 0 ? std::sqrt(ap2) : T(0);
  T t1, t2 = 0, t3;
  if (ap > A) {
    ap = A;
    t1 = (A - b0) / J;
    t3 = A / J;
    t2 = (wt - w0 - (A * A - b0 * b0) / (2 * J) - A * A / (2 * J)) / A;
    if (t2 < 0) t2 = 0;
  } else {
    t1 = (ap - b0) / J;
    t3 = ap / J;
  }
  if (t1 < 0) t1 = 0;
  dur[0] = t1;
  dur[1] = t2;
  dur[2] = t3;
  jerk[0] = s * J;
  jerk[1] = 0;
  jerk[2] = -s * J;
}

template <class T>
void advance(T& p, T& v, T& a, T dt, T j) {
  p += dt * (v + dt * (a / 2 + dt * j / 6));
  v += dt * (a + dt * j / 2);
  a += dt * j;
}

// Profile with peak velocity vp, cruise time tc (segment 3). Fills dur/jerk.
template <class T>
void shape(T v0, T a0, T vp, T A, T J, T dur[7], T jerk[7]) {
  velocity_change(v0, a0, vp, A, J, dur, jerk);
  dur[3] = 0;
  jerk[3] = 0;
  velocity_change(vp, T(0), T(0), A, J, dur + 4, jerk + 4);
}

// Displacement and total time of the profile with peak vp and no cruise.
template <class T>
void displacement(T v0, T a0, T vp, T A, T J, T& dist, T& time) {
  T dur[7], jerk[7];
  shape(v0, a0, vp, A, J, dur, jerk);
  T p = 0, v = v0, a = a0;
  time = 0;
  for (int k = 0; k < 7; ++k) {
    advance(p, v, a, dur[k], jerk[k]);
    time += dur[k];
  }
  dist = p;
}

template <class T>
constexpr int kIterations = sizeof(T) <= 4 ? 40 : 64;

}  // namespace scurve

template <class T>
class JointTrajectory {
 public:
  // Plans from (q0, v0, a0) to q1 at rest. v0/a0 may be null (= at rest). Returns false when
  // the inputs are not finite, n is out of range or a limit is not positive.
  bool plan(int n, const T* q0, const T* v0, const T* a0, const T* q1, const JointLimits<T>* lim,
            T speed_scale = T(1)) {
    if (n < 1 || n > kMaxJoints) return false;
    if (!(speed_scale > T(0)) || speed_scale > T(1)) speed_scale = T(1);
    Joint jt[kMaxJoints];
    T tmax = 0;
    for (int i = 0; i < n; ++i) {
      Joint& J = jt[i];
      J.q0 = q0[i];
      J.v0 = v0 ? v0[i] : T(0);
      J.a0 = a0 ? a0[i] : T(0);
      J.D = q1[i] - q0[i];
      if (!std::isfinite(J.q0) || !std::isfinite(q1[i]) || !std::isfinite(J.v0) ||
          !std::isfinite(J.a0) || !std::isfinite(J.D))
        return false;
      if (!(lim[i].v_max > 0) || !(lim[i].a_max > 0) || !(lim[i].j_max > 0)) return false;
      J.V = lim[i].v_max * speed_scale;
      J.A = lim[i].a_max * speed_scale * speed_scale;
      J.Jm = lim[i].j_max * speed_scale * speed_scale * speed_scale;
      if (std::fabs(J.a0) > J.A) J.A = std::fabs(J.a0);
      min_time(J);
      if (J.time > tmax) tmax = J.time;
    }
    for (int i = 0; i < n; ++i) {
      if (jt[i].time < tmax) stretch(jt[i], tmax);
      build(jt[i], q1[i], prof_[i]);
    }
    n_ = n;
    duration_ = 0;
    for (int i = 0; i < n; ++i)
      if (prof_[i].t[7] > duration_) duration_ = prof_[i].t[7];
    return true;
  }

  T duration() const { return duration_; }
  int joints() const { return n_; }
  const ScurveProfile<T>& profile(int i) const { return prof_[i]; }

  // State at time t (clamped to [0, duration]); v, a may be null.
  void sample(T t, T* q, T* v, T* a) const {
    for (int i = 0; i < n_; ++i) {
      const ScurveProfile<T>& P = prof_[i];
      if (!(t < P.t[7])) {
        q[i] = P.target;
        if (v) v[i] = 0;
        if (a) a[i] = 0;
        continue;
      }
      int k = 0;
      while (k < 6 && !(t < P.t[k + 1])) ++k;
      T dt = t - P.t[k];
      if (dt < 0) dt = 0;
      T p = P.p[k], vv = P.v[k], aa = P.a[k];
      scurve::advance(p, vv, aa, dt, P.jerk[k]);
      q[i] = p;
      if (v) v[i] = vv;
      if (a) a[i] = aa;
    }
  }

 private:
  struct Joint {
    T q0 = 0, v0 = 0, a0 = 0, D = 0, V = 1, A = 1, Jm = 1;
    T vp = 0, tc = 0, time = 0;
  };

  // Minimum-time peak velocity and cruise for one joint.
  static void min_time(Joint& J) {
    if (J.D == T(0) && J.v0 == T(0) && J.a0 == T(0)) {
      J.vp = J.tc = J.time = 0;
      return;
    }
    T dist, time;
    scurve::displacement(J.v0, J.a0, J.V, J.A, J.Jm, dist, time);
    if (dist <= J.D) {
      J.vp = J.V;
      J.tc = (J.D - dist) / J.V;
      J.time = time + J.tc;
      return;
    }
    scurve::displacement(J.v0, J.a0, -J.V, J.A, J.Jm, dist, time);
    if (dist >= J.D) {
      J.vp = -J.V;
      J.tc = (dist - J.D) / J.V;
      J.time = time + J.tc;
      return;
    }
    // The peak lies between: f(vp) = D with no cruise; f grows with vp.
    T lo = -J.V, hi = J.V;
    for (int it = 0; it < scurve::kIterations<T>; ++it) {
      const T mid = (lo + hi) / 2;
      scurve::displacement(J.v0, J.a0, mid, J.A, J.Jm, dist, time);
      if (dist < J.D)
        lo = mid;
      else
        hi = mid;
    }
    J.vp = (lo + hi) / 2;
    scurve::displacement(J.v0, J.a0, J.vp, J.A, J.Jm, dist, time);
    J.tc = 0;
    J.time = time;
  }

  // Lowers |vp| (towards 0, same sign) until the profile lasts `target` seconds.
  static void stretch(Joint& J, T target) {
    if (J.vp == T(0)) return;  // already stopping exactly on target: it holds there
    auto total = [&J](T vp, T& tc) {
      T dist, time;
      scurve::displacement(J.v0, J.a0, vp, J.A, J.Jm, dist, time);
      tc = (J.D - dist) / vp;
      if (tc < 0) tc = 0;
      return time + tc;
    };
    T tc;
    T hi = J.vp, lo = J.vp * T(1e-6);
    if (total(lo, tc) < target) {  // cannot be slowed that far: take the slowest
      J.vp = lo;
      J.tc = tc;
      return;
    }
    for (int it = 0; it < scurve::kIterations<T>; ++it) {
      const T mid = (lo + hi) / 2;
      if (total(mid, tc) > target)
        lo = mid;
      else
        hi = mid;
    }
    J.vp = hi;
    total(hi, J.tc);
  }

  static void build(const Joint& J, T q1, ScurveProfile<T>& P) {
    T dur[7];
    scurve::shape(J.v0, J.a0, J.vp, J.A, J.Jm, dur, P.jerk);
    dur[3] = J.tc;
    P.t[0] = 0;
    P.p[0] = J.q0;
    P.v[0] = J.v0;
    P.a[0] = J.a0;
    for (int k = 0; k < 7; ++k) {
      P.t[k + 1] = P.t[k] + dur[k];
      P.p[k + 1] = P.p[k];
      P.v[k + 1] = P.v[k];
      P.a[k + 1] = P.a[k];
      scurve::advance(P.p[k + 1], P.v[k + 1], P.a[k + 1], dur[k], P.jerk[k]);
    }
    P.target = q1;
  }

  int n_ = 0;
  T duration_ = 0;
  ScurveProfile<T> prof_[kMaxJoints];
};

}  // namespace armfw
