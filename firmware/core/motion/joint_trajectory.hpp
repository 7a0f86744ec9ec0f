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
// stay continuous. speed_scale in (0, 1] slows time uniformly (v * s, a * s^2, j * s^3) for a
// joint that starts at rest. A joint that starts moving keeps its full acceleration and jerk
// (only its velocity is scaled): braking a 2 rad/s joint at a 0.1-scaled 0.08 rad/s^2 would
// carry it 25 rad past its target.
//
// The velocity limit is never passed: a start whose acceleration would carry the velocity
// beyond max(scaled v_max, |v0|) while the jerk brings it to zero gets a higher jerk for that
// joint (the velocity limit protects the servo; the jerk limit only the smoothness). A start
// with |a0| > a_max keeps its acceleration until the jerk can bring it down.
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
constexpr int kIterations = 80;
template <class T>
constexpr T kRootTol = sizeof(T) <= 4 ? T(1e-7) : T(1e-15);

// Root of g between lo and hi (g(lo), g(hi) of opposite signs or zero): Illinois false
// position, falling back to bisection; stops when |g| <= gtol. Returns the best point seen.
template <class T, class G>
T find_root(const G& g, T lo, T hi, T glo, T ghi, T gtol) {
  T best = std::fabs(glo) < std::fabs(ghi) ? lo : hi;
  T gbest = std::fabs(glo) < std::fabs(ghi) ? std::fabs(glo) : std::fabs(ghi);
  int side = 0;
  for (int it = 0; it < kIterations<T> && gbest > gtol; ++it) {
    T x = (lo * ghi - hi * glo) / (ghi - glo);
    const T a = lo < hi ? lo : hi, b = lo < hi ? hi : lo;
    if (!(x > a && x < b) || it % 8 == 7) x = (lo + hi) / 2;
    if (!(x > a && x < b)) break;  // interval exhausted
    const T gx = g(x);
    if (std::fabs(gx) < gbest) {
      gbest = std::fabs(gx);
      best = x;
    }
    if ((gx < 0) == (glo < 0)) {
      lo = x;
      glo = gx;
      if (side == -1) ghi /= 2;
      side = -1;
    } else {
      hi = x;
      ghi = gx;
      if (side == 1) glo /= 2;
      side = 1;
    }
  }
  return best;
}

// Roots of g on [lo, hi] located by a scan of kScan intervals and refined; among those with
// valid(x), the one with the lowest cost(x). false if there is none.
template <class T, class G, class V, class C>
bool scan_roots(const G& g, T lo, T hi, T gtol, const V& valid, const C& cost, T& out) {
  constexpr int kScan = 24;
  bool found = false;
  T best_cost = 0;
  T x0 = lo, g0 = g(lo);
  for (int k = 1; k <= kScan; ++k) {
    const T x1 = lo + (hi - lo) * T(k) / T(kScan);
    const T g1 = g(x1);
    if ((g0 <= 0 && g1 >= 0) || (g0 >= 0 && g1 <= 0)) {
      const T x = find_root(g, x0, x1, g0, g1, gtol);
      if (std::fabs(g(x)) <= 8 * gtol && valid(x)) {
        const T c = cost(x);
        if (!found || c < best_cost) {
          found = true;
          best_cost = c;
          out = x;
        }
      }
    }
    x0 = x1;
    g0 = g1;
  }
  return found;
}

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
      const bool at_rest = J.v0 == T(0) && J.a0 == T(0);
      J.V = lim[i].v_max * speed_scale;
      J.A = at_rest ? lim[i].a_max * speed_scale * speed_scale : lim[i].a_max;
      J.Jm = at_rest ? lim[i].j_max * speed_scale * speed_scale * speed_scale : lim[i].j_max;
      if (std::fabs(J.a0) > J.A) J.A = std::fabs(J.a0);
      // Blending from a start with acceleration a0: at jerk j the velocity keeps changing by
      // a0^2 / (2 j) (in a0's direction) while the acceleration is brought to zero. With a low
      // speed_scale (small j) or a start close to v_max that passes the velocity limit, by far
      // (a0 = -8, j = 1.2: 27 rad/s). The velocity limit protects the servo, the jerk limit only
      // the smoothness: raise this joint's jerk just enough that the velocity stays within
      // max(scaled v_max, |v0|), which is never above the joint's v_max.
      if (J.a0 != T(0)) {
        const T vcap = std::fmax(J.V, std::fabs(J.v0));
        const T room = std::fmax(vcap - (J.a0 > 0 ? J.v0 : -J.v0), lim[i].v_max * T(1e-4));
        if (J.a0 * J.a0 / (2 * J.Jm) > room) J.Jm = J.a0 * J.a0 / (2 * room);
      }
      min_time(J);
      if (J.time > tmax) tmax = J.time;
    }
    // Stretch every faster joint to tmax. From a moving start a joint can have durations it
    // cannot take (a blocked interval just above its minimum); then the common duration grows
    // until every joint fits.
    Joint st[kMaxJoints];
    for (int attempt = 0; attempt < 40; ++attempt) {
      bool all = true;
      for (int i = 0; i < n && all; ++i) {
        st[i] = jt[i];
        if (jt[i].time < tmax) all = stretch(st[i], tmax);
      }
      if (all) break;
      tmax *= T(1.03);
      for (int i = 0; i < n; ++i) st[i] = jt[i];
    }
    for (int i = 0; i < n; ++i) build(st[i], q1[i], prof_[i]);
    n_ = n;
    duration_ = 0;
    for (int i = 0; i < n; ++i)
      if (prof_[i].t[7] > duration_) duration_ = prof_[i].t[7];
    return true;
  }

  T duration() const { return duration_; }
  int joints() const { return n_; }

  // The lowest and highest position joint i passes through (segment ends and the points where
  // its velocity crosses zero). A move blended from a fast start can pass its target, and its
  // start, before it settles: this is what must lie inside the joint limits.
  void extent(int i, T* lo, T* hi) const {
    const ScurveProfile<T>& P = prof_[i];
    T l = P.p[0], h = P.p[0];
    auto see = [&](T x) {
      if (x < l) l = x;
      if (x > h) h = x;
    };
    for (int k = 0; k < ScurveProfile<T>::kSegments; ++k) {
      const T len = P.t[k + 1] - P.t[k];
      if (!(len > 0)) continue;
      // v(t) = v + a t + j t^2 / 2 on [0, len]: its roots are where the position turns.
      const T v = P.v[k], a = P.a[k], j = P.jerk[k];
      T roots[2];
      int nr = 0;
      if (j == T(0)) {
        if (a != T(0)) roots[nr++] = -v / a;
      } else {
        const T disc = a * a - 2 * j * v;
        if (disc >= 0) {
          const T sq = std::sqrt(disc);
          roots[nr++] = (-a + sq) / j;
          roots[nr++] = (-a - sq) / j;
        }
      }
      for (int r = 0; r < nr; ++r) {
        if (!(roots[r] > 0 && roots[r] < len)) continue;
        T p = P.p[k], vv = v, aa = a;
        scurve::advance(p, vv, aa, roots[r], j);
        see(p);
      }
      T p = P.p[k], vv = v, aa = a;
      scurve::advance(p, vv, aa, len, j);
      see(p);
    }
    see(P.target);
    *lo = l;
    *hi = h;
  }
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
    const T sgn = J.D < 0 ? T(-1) : T(1), d = std::fabs(J.D);
    if (J.v0 == T(0) && J.a0 == T(0)) {
      // From rest, closed form: D = 2 vp^1.5 / sqrt(J) below vp = A^2/J, else vp^2/A + vp A/J.
      const T vj = J.A * J.A / J.Jm;
      T vp = std::cbrt(d * d * J.Jm / 4);
      if (vp > vj) vp = (-vj + std::sqrt(vj * vj + 4 * J.A * d)) / 2;
      J.vp = sgn * vp;
    } else {
      // f is monotone except near the start's coasting velocity, where several peaks can
      // land on D: try the whole bracket first, scan for the fastest root if that fails.
      auto g = [&J](T vp) {
        T f, tm;
        scurve::displacement(J.v0, J.a0, vp, J.A, J.Jm, f, tm);
        return f - J.D;
      };
      T f_lo, f_hi, tm;
      scurve::displacement(J.v0, J.a0, -J.V, J.A, J.Jm, f_lo, tm);
      scurve::displacement(J.v0, J.a0, J.V, J.A, J.Jm, f_hi, tm);
      const T gtol = scurve::kRootTol<T> * (d + T(1));
      J.vp = scurve::find_root(g, -J.V, J.V, f_lo - J.D, f_hi - J.D, gtol);
      if (!(std::fabs(g(J.vp)) <= 8 * gtol)) {
        auto any = [](T) { return true; };
        auto duration = [&J](T vp) {
          T f, t;
          scurve::displacement(J.v0, J.a0, vp, J.A, J.Jm, f, t);
          return t;
        };
        scurve::scan_roots(g, -J.V, J.V, gtol, any, duration, J.vp);
      }
    }
    scurve::displacement(J.v0, J.a0, J.vp, J.A, J.Jm, dist, time);
    J.tc = 0;
    J.time = time;
  }

  // Lowers |vp| (towards 0, same sign) until the profile lasts `target` seconds. Solved as
  // g(vp) = vp (target - t_ramps(vp)) - (D - f(vp)) = 0, which is smooth down to vp = 0
  // (a stop), unlike the duration itself.
  static bool stretch(Joint& J, T target) {
    if (J.vp == T(0)) return true;  // already stopping exactly on target: it holds there
    auto g = [&J, target](T vp) {
      T f, tm;
      scurve::displacement(J.v0, J.a0, vp, J.A, J.Jm, f, tm);
      return vp * (target - tm) - (J.D - f);
    };
    const T gtol = scurve::kRootTol<T> * (std::fabs(J.D) + T(1));
    auto ramps = [&J](T vp) {
      T f, tm;
      scurve::displacement(J.v0, J.a0, vp, J.A, J.Jm, f, tm);
      return tm;
    };
    const T g0 = g(T(0)), g1 = g(J.vp);
    T vp = J.vp;
    bool ok = false;
    if ((g0 <= 0 && g1 >= 0) || (g0 >= 0 && g1 <= 0)) {
      vp = scurve::find_root(g, T(0), J.vp, g0, g1, gtol);
      ok = std::fabs(g(vp)) <= 8 * gtol && ramps(vp) <= target + gtol;
    }
    if (!ok) {
      // Non-monotone near the coasting velocity: any peak whose ramps fit in the time will do.
      auto fits = [&](T x) { return ramps(x) <= target + gtol; };
      auto none = [](T) { return T(0); };
      ok = scurve::scan_roots(g, -J.V, J.V, gtol, fits, none, vp);
    }
    if (!ok) return false;
    J.vp = vp;
    // Cruise for the exact remaining time: the arrival is synchronous, and the position
    // error is the root residual |g| (<= kRootTol * (|D| + 1)), removed at the end.
    T f, tm;
    scurve::displacement(J.v0, J.a0, J.vp, J.A, J.Jm, f, tm);
    J.tc = target - tm;
    if (J.tc < 0) J.tc = 0;
    return true;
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
      if (k == 2) {  // the cruise starts exactly at (vp, 0): no rounding left to integrate
        P.v[3] = J.vp;
        P.a[3] = 0;
      }
    }
    P.target = q1;
  }

  int n_ = 0;
  T duration_ = 0;
  ScurveProfile<T> prof_[kMaxJoints];
};

}  // namespace armfw
