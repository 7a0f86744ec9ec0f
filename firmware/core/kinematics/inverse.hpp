// Closed-form inverse kinematics for 6R ortho-parallel arms with a spherical wrist (the class
// accepted by classify(), core/kinematics/classify.hpp). Every branch, no iteration, no heap.
// The model must be of that class (the firmware refuses any other configuration): the rotations
// are written out for its twists, which ArmModel::load snaps to exact 0 / +-pi/2. In float (the
// MCU) the angles come from detail::ik_atan2, a polynomial as accurate as libm's atan2f.
//
//   armfw::IkSolution<double> sol[armfw::kMaxIkSolutions];
//   armfw::IkStatus st;
//   int n = armfw::solve_ik(model, T_base_tcp, q_now, sol, &st);   // 0..8 solutions
//   int k = armfw::best_solution(model, sol, n, q_now);              // -1: none within limits
//
// Branches: bit 0 = shoulder (wrist centre in front of / behind joint 1), bit 1 = elbow
// (up/down), bit 2 = wrist flip (q5 sign). Degenerate cases collapse branches instead of
// producing NaN:
//   - wrist singularity (q5 ~ 0 or pi): q4 keeps the seed value, q6 takes the rest; one wrist
//     branch is returned;
//   - wrist centre on the joint-1 axis (only if d2 + d3 = 0): q1 keeps the seed value;
//   - arm fully stretched or folded (elbow singularity): the two elbow branches coincide and one
//     is returned.
// Angles are shifted by multiples of 2*pi into [q_min, q_max] where that is possible (nearest
// the seed among the admissible shifts); each solution is flagged in or out of the limits.
#pragma once

#include <cmath>
#include <cstdint>

#include "core/kinematics/arm_model.hpp"

namespace armfw {

constexpr int kMaxIkSolutions = 8;

template <class T>
using Pose = Transform<T>;  // T_base_tcp

// Why no usable solution exists. Mirrors NackReason in proto/armlink.proto where one exists.
enum class IkStatus : uint8_t {
  kOk = 0,
  kOutOfReach = 4,              // NACK_UNREACHABLE: the wrist centre is outside the workspace
  kOrientationUnreachable = 5,  // NACK_ORIENTATION: arm joints fit, the wrist cannot within limits
  kAllBranchesLimited = 6,      // NACK_ALL_BRANCHES_LIMITED: solutions exist, none within limits
  kBadInput = 1,                // NACK_MALFORMED: non-finite pose or seed
};

template <class T>
struct IkSolution {
  T q[kMaxJoints] = {};
  bool in_limits = false;      // all six joints within [q_min, q_max]
  bool arm_in_limits = false;  // joints 1..3 within their limits
  uint8_t branch = 0;          // bit 0 shoulder, bit 1 elbow, bit 2 wrist
  bool wrist_singular = false;
  // Distances from the three singularities, for path checks: |sin q5|, |sin| of the elbow
  // angle (0 = stretched or folded), and the wrist centre's radius r (m) about the
  // joint-1 offset cylinder (0 = on the shoulder singularity).
  T wrist_sin = 0, elbow_sin = 0, shoulder_r = 0;
};

template <class T>
struct IkTolerance {
  static constexpr bool kFloat = sizeof(T) <= 4;
  static constexpr T kLength = kFloat ? T(1e-5) : T(1e-10);  // m, reach clamping
  static constexpr T kWrist = kFloat ? T(1e-5) : T(1e-10);   // |sin q5| below: singular
  static constexpr T kAxis = kFloat ? T(1e-6) : T(1e-12);    // m, point on an axis
  static constexpr T kElbow = kFloat ? T(1e-4) : T(1e-7);    // |sin gamma| below: stretched
  static constexpr T kLimit = kFloat ? T(1e-4) : T(1e-7);    // rad, limit flag slack
};

namespace detail {

template <class T>
constexpr T kTwoPi = T(6.283185307179586476925);

// The rest of wrap_into_limits, out of line: base (q shifted to within half a turn of the
// seed) lies outside the limits. The distance to the seed grows with every further turn in
// either direction, so the nearest admissible shift is the first one (of at most two turns)
// that enters the limits from base's side, if that one is not already past them.
template <class T>
__attribute__((noinline)) bool wrap_outside(T& q, T base, T lo, T hi) {
  const T tol = IkTolerance<T>::kLimit;
  const T step = base < lo - tol ? kTwoPi<T> : -kTwoPi<T>;
  for (int k = 1; k <= 2; ++k) {
    const T c = base + T(k) * step;
    if (c >= lo - tol && c <= hi + tol) {
      q = c;
      return true;
    }
    if (step > 0 ? c > hi + tol : c < lo - tol) break;  // jumped over the limits
  }
  q = base;
  return false;
}

// Shift q by 2*pi*k into the limits, nearest the seed; flags whether that succeeded. Inlined:
// it runs for every joint of every branch (34 times in a full solve), and the usual case ends
// at the first test.
template <class T>
__attribute__((always_inline)) inline bool wrap_into_limits(T& q, T seed, T lo, T hi) {
  const T tol = IkTolerance<T>::kLimit;
  // Nearest whole turn, rounded half away from zero like std::round, without its libm call and
  // the division. |x| stays far below 2^31: q and the seed are finite joint angles of a few
  // turns at most.
  const T x = (q - seed) * (T(1) / kTwoPi<T>);
  const T turns = x >= 0 ? T(long(x + T(0.5))) : -T(long(T(0.5) - x));
  const T base = q - kTwoPi<T> * turns;
  if (base >= lo - tol && base <= hi + tol) {  // the shift nearest the seed is admissible
    q = base;
    return true;
  }
  return wrap_outside(q, base, lo, hi);
}

// a^T v.
template <class T>
Vec3<T> mul_t(const Mat3<T>& a, const Vec3<T>& v) {
  return {a.m[0][0] * v.x + a.m[1][0] * v.y + a.m[2][0] * v.z,
          a.m[0][1] * v.x + a.m[1][1] * v.y + a.m[2][1] * v.z,
          a.m[0][2] * v.x + a.m[1][2] * v.y + a.m[2][2] * v.z};
}

// The IK's atan2. In double, libm's. In float (the MCU), a minimax polynomial: newlib's
// atan2f costs 119 instructions on the M4 (argument classification, two divisions, an 11-term
// series; tools/mcu-cost), this one 54 with one division, and it is as accurate in absolute
// terms (tests/kinematics/ik_float_test.cpp: |error| <= 2.25e-7 rad against atan2 in double,
// the host libm's atan2f 2.5e-7; the IK calls it up to 22 times). The octant reduction
// t = min/max in [0, 1], atan(t) = t P(t^2) with P of degree 8 fitted for relative error
// (Remez, max 1.5e-8), and the octant's offset (0, pi/2 or pi, each as a float plus its
// rounding error) added last, so that the result is rounded once. y = -0 counts as +0.
inline float ik_atan2(float y, float x) {
  const float ax = std::fabs(x), ay = std::fabs(y);
  const bool steep = ay > ax;
  const float num = steep ? ax : ay, den = steep ? ay : ax;
  if (!(den > 0.0f)) return std::atan2(y, x);  // (0, 0): libm's signed zeros and pi
  const float t = num / den, t2 = t * t;
  float p = 0.002849889719638653f;
  p = p * t2 - 0.016068629335899108f;
  p = p * t2 + 0.04269151983583192f;
  p = p * t2 - 0.07504294581017855f;
  p = p * t2 + 0.10640934040993341f;
  p = p * t2 - 0.14203644468839235f;
  p = p * t2 + 0.19992619391577574f;
  p = p * t2 - 0.33333073345008596f;
  p = p * t2 + 0.9999999847657534f;
  const float r = t * p;
  // atan2 = offset +- atan(t): (0, +) below the diagonal on the right, (pi/2, -) above it,
  // (pi/2, +) above it on the left, (pi, -) below it on the left; mirrored for y < 0.
  const bool left = x < 0.0f;
  float hi = 0.0f, lo = 0.0f;
  if (steep) {
    hi = 1.57079637050628662f;  // float(pi/2)
    lo = -4.37113900018624e-8f;  // pi/2 - float(pi/2)
  } else if (left) {
    hi = 3.14159274101257324f;  // float(pi)
    lo = -8.74227800037248e-8f;  // pi - float(pi)
  }
  const float v = hi + ((steep != left ? -r : r) + lo);
  return y < 0.0f ? -v : v;
}
inline double ik_atan2(double y, double x) {
  return std::atan2(y, x);
}

template <class T>
bool finite_pose(const Pose<T>& p) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(p.p[i])) return false;
    for (int j = 0; j < 3; ++j)
      if (!std::isfinite(p.R.m[i][j])) return false;
  }
  return true;
}

}  // namespace detail

// All solutions for T_base_tcp. seed (may be null = zeros) resolves the degenerate cases and
// the 2*pi shifts. Returns the number written to out (0..8); status (may be null) is kOk if at
// least one solution lies within the limits, otherwise the reason. `branches` is a mask over
// IkSolution::branch (bit b = branch b); only those are solved (a line that tracks one branch
// pays for one instead of eight). Branches that coincide in a degenerate case are solved as the
// lower-numbered one.
template <class T>
int solve_ik(const ArmModel<T>& m, const Pose<T>& T_base_tcp, const T* seed_in,
             IkSolution<T> out[kMaxIkSolutions], IkStatus* status = nullptr,
             uint8_t branches = 0xFF);

// Index of the in-limit solution nearest the seed: minimises sum w_i (q_i - seed_i)^2, with
// w_i = weights[i] or, if weights is null, 1 / v_max_i^2 (nearest in travel time). -1 if none.
template <class T>
int best_solution(const ArmModel<T>& m, const IkSolution<T>* sol, int n, const T* seed,
                  const T* weights = nullptr) {
  int best = -1;
  T best_cost = 0;
  T w[kMaxJoints], s0[kMaxJoints];  // once, not per solution: six divisions instead of 48
  for (int i = 0; i < kMaxJoints; ++i) {
    w[i] = weights ? weights[i] : T(1) / (m.v_max[i] * m.v_max[i]);
    s0[i] = seed ? seed[i] : T(0);
  }
  for (int k = 0; k < n; ++k) {
    if (!sol[k].in_limits) continue;
    T cost = 0;
    for (int i = 0; i < kMaxJoints; ++i) {
      const T d = sol[k].q[i] - s0[i];
      cost += w[i] * d * d;
    }
    if (best < 0 || cost < best_cost) {
      best = k;
      best_cost = cost;
    }
  }
  return best;
}

// The reason for a solution set: kOk if one is within limits.
template <class T>
IkStatus ik_status(const IkSolution<T>* sol, int n) {
  if (n == 0) return IkStatus::kOutOfReach;
  bool arm_ok = false;
  for (int k = 0; k < n; ++k) {
    if (sol[k].in_limits) return IkStatus::kOk;
    arm_ok = arm_ok || sol[k].arm_in_limits;
  }
  return arm_ok ? IkStatus::kOrientationUnreachable : IkStatus::kAllBranchesLimited;
}

// One-call form: the best solution into q_out. Returns the status (kOk = q_out written).
template <class T>
IkStatus ik_nearest(const ArmModel<T>& m, const Pose<T>& T_base_tcp, const T* seed,
                    T q_out[kMaxJoints]) {
  IkSolution<T> sol[kMaxIkSolutions];
  IkStatus st;
  const int n = solve_ik(m, T_base_tcp, seed, sol, &st);
  if (st != IkStatus::kOk) return st;
  const int k = best_solution(m, sol, n, seed);
  for (int i = 0; i < kMaxJoints; ++i) q_out[i] = sol[k].q[i];
  return IkStatus::kOk;
}

template <class T>
int solve_ik(const ArmModel<T>& m, const Pose<T>& T_base_tcp, const T* seed_in,
             IkSolution<T> out[kMaxIkSolutions], IkStatus* status, uint8_t branches) {
  // The class fixes the twists (classify()): alpha1, alpha3, alpha4, alpha5 = +-pi/2 and
  // alpha2 = 0, snapped exactly by ArmModel::load (cos 0, sin +-1; cos 1, sin 0). Every
  // rotation below is written out for those values, so a branch costs a few dozen multiplies
  // instead of the 3x3 products of the general D-H form, and what the branches share is
  // computed once: the wrist centre for all eight, joint 1 and the elbow triangle per shoulder,
  // the first three joints (and the wrist's rotation M) per shoulder-elbow pair, whose two
  // wrist solutions differ only by the flip.
  using Tol = IkTolerance<T>;
  using detail::ik_atan2;
  T seed[kMaxJoints] = {};
  bool ok = detail::finite_pose(T_base_tcp);
  if (seed_in)
    for (int i = 0; i < kMaxJoints; ++i) {
      seed[i] = seed_in[i];
      ok = ok && std::isfinite(seed[i]);
    }
  if (!ok) {
    if (status) *status = IkStatus::kBadInput;
    return 0;
  }
  if ((branches & 0xFF) == 0) {
    if (status) *status = IkStatus::kOutOfReach;
    return 0;
  }
  const LinkParams<T>* L = m.link;
  // Flange pose in link-0 coordinates, T06 = base^-1 T_base_tcp tool^-1, is needed only as
  // the wrist centre pw = T06 c6 and two columns of R06 Rx(alpha6)^T (v0, v2 below).
  const Mat3<T>&Rb = m.base.R, &Rg = T_base_tcp.R, &Rt = m.tool.R;
  const Vec3<T> c6{-L[5].a, -L[5].sa * L[5].d, -L[5].ca * L[5].d};
  const Vec3<T> pw = detail::mul_t(Rb, Rg * detail::mul_t(Rt, c6 - m.tool.p) + T_base_tcp.p -
                                           m.base.p);
  const Vec3<T> v0 = detail::mul_t(Rb, Rg * Vec3<T>{Rt.m[0][0], Rt.m[0][1], Rt.m[0][2]});
  const Vec3<T> v2 = detail::mul_t(
      Rb, Rg * detail::mul_t(Rt, Vec3<T>{T(0), L[5].sa, L[5].ca}));

  const T s1 = L[0].sa, s3 = L[2].sa, s4 = L[3].sa, s5 = L[4].sa;
  const T a1 = L[0].a, a2 = L[1].a, a3 = L[2].a, d1 = L[0].d, d4 = L[3].d;
  const T h = L[1].d + L[2].d;
  const T A = std::fabs(a2), Lf = std::sqrt(a3 * a3 + d4 * d4);
  const T th_seed[3] = {seed[0] + L[0].theta_offset, seed[1] + L[1].theta_offset,
                        seed[3] + L[3].theta_offset};
  const T pi = detail::kTwoPi<T> / 2;

  // Joint 1: (px, py) = Rz(th1) (r, -s1 h) with r = +-sqrt(rho^2 - h^2).
  const T rho = std::sqrt(pw.x * pw.x + pw.y * pw.y);
  const T ah = std::fabs(h);
  if (rho - ah < -Tol::kLength) {
    if (status) *status = IkStatus::kOutOfReach;
    return 0;
  }
  const T r0 = rho - ah <= 0 ? T(0) : std::sqrt((rho - ah) * (rho + ah));
  const bool on_axis = rho < Tol::kAxis;

  // All joint sines/cosines follow algebraically from the geometry; atan2 only for the angles.
  const T cphi = a3 / Lf, sphi = s3 * d4 / Lf;  // phi = atan2(s3 d4, a3)
  int n = 0;
  for (int sh = 0; sh < 2; ++sh) {
    if ((branches & (0x55u << sh)) == 0) continue;  // no wanted branch has this shoulder
    const T r = sh == 0 ? r0 : -r0;
    if (sh == 1 && r0 == T(0) && !on_axis) continue;  // shoulder branches coincide
    // Planar 2-link in the joint-2 plane: (x1, y1) = e^{i th2} (a2 + Lf e^{i gamma}).
    const T x1 = r - a1, y1 = s1 * (pw.z - d1);
    const T D = std::sqrt(x1 * x1 + y1 * y1);
    const T outer = A + Lf - D, inner = D - std::fabs(A - Lf);
    if (outer < -Tol::kLength || inner < -Tol::kLength) continue;
    T th1, c1, sn1;
    if (on_axis) {
      th1 = th_seed[0] + (sh == 0 ? T(0) : pi);
      c1 = std::cos(th1);
      sn1 = std::sin(th1);
    } else {
      // th1 = atan2(py, px) - atan2(-s1 h, r); both vectors have length rho.
      const T ca = pw.x / rho, sa = pw.y / rho, cb = r / rho, sb = -s1 * h / rho;
      c1 = ca * cb + sa * sb;
      sn1 = sa * cb - ca * sb;
      th1 = ik_atan2(sn1, c1);
    }
    T q1 = th1 - L[0].theta_offset;
    const bool q1_ok = detail::wrap_into_limits(q1, seed[0], m.q_min[0], m.q_max[0]);
    const T sg2 = (outer > 0 ? outer : T(0)) * (A + Lf + D) * (inner > 0 ? inner : T(0)) *
                  (D + std::fabs(A - Lf));
    T sgam = std::sqrt(sg2) / (2 * A * Lf);
    // Within kElbow of stretched/folded the reach error of merging the branches is
    // second order (~Lf kElbow^2): return one.
    if (sgam < Tol::kElbow) sgam = 0;
    T cgam = (D * D - A * A - Lf * Lf) / (2 * a2 * Lf);
    if (cgam > 1) cgam = 1;
    if (cgam < -1) cgam = -1;
    // (cos, sin) of gamma for elbow 0; elbow 1 is its mirror (-gamma): the two share every
    // magnitude.
    const T hg = std::sqrt(cgam * cgam + sgam * sgam);
    const T cg = cgam / hg, sg0 = sgam / hg;
    const T ex = a2 + Lf * cg, ey0 = Lf * sg0, he = std::sqrt(ex * ex + ey0 * ey0);
    const bool planar_degenerate = D < Tol::kAxis || he < Tol::kAxis;
    T cy = 0, sy = 0, ce = 0, se0 = 0, c2s = 0, s2s = 0;
    if (planar_degenerate) {
      c2s = std::cos(th_seed[1]);
      s2s = std::sin(th_seed[1]);
    } else {
      cy = x1 / D;
      sy = y1 / D;
      ce = ex / he;
      se0 = ey0 / he;
    }
    // u0, u2: v0, v2 taken through Rz(th1) Rx(alpha1), shared by both elbows.
    const T u0x = c1 * v0.x + sn1 * v0.y, u0y = s1 * v0.z, u0z = s1 * (sn1 * v0.x - c1 * v0.y);
    const T u2x = c1 * v2.x + sn1 * v2.y, u2y = s1 * v2.z, u2z = s1 * (sn1 * v2.x - c1 * v2.y);
    for (int el = 0; el < 2; ++el) {
      if (el == 1 && sgam == T(0)) continue;  // elbow branches coincide
      if ((branches & (0x11u << (sh | el << 1))) == 0) continue;
      const T sg = el == 0 ? sg0 : -sg0;
      const T c3 = cg * cphi - sg * sphi, sn3 = sg * cphi + cg * sphi;  // th3 = gamma + phi
      const T th3 = ik_atan2(sn3, c3);
      T th2, c2, sn2;
      if (planar_degenerate) {
        th2 = th_seed[1];
        c2 = c2s;
        sn2 = s2s;
      } else {
        const T se = el == 0 ? se0 : -se0;
        c2 = cy * ce + sy * se;
        sn2 = sy * ce - cy * se;
        th2 = ik_atan2(sn2, c2);
      }
      // Wrist: M = R03^T R06 Rx(alpha6)^T = Rz(th4) Rx(alpha4) Rz(th5) Rx(alpha5) Rz(th6), with
      // R03 = Rz(th1) Rx(alpha1) Rz(th2 + th3) Rx(alpha3). Columns 0 and 2 of M are all the
      // wrist needs.
      const T c23 = c2 * c3 - sn2 * sn3, s23 = sn2 * c3 + c2 * sn3;
      const T M02 = c23 * u2x + s23 * u2y, M12 = s3 * u2z, M22 = s3 * (s23 * u2x - c23 * u2y);
      const T M00 = c23 * u0x + s23 * u0y, M10 = s3 * u0z, M20 = s3 * (s23 * u0x - c23 * u0y);
      const T c5 = -s4 * s5 * M22;
      const T s5sq = M02 * M02 + M12 * M12;
      const T s5abs = std::sqrt(s5sq);
      const bool singular = s5abs < Tol::kWrist;
      T th4, th5, n00, n10;
      if (singular) {
        th4 = th_seed[2];
        const T c4 = std::cos(th4), sn4 = std::sin(th4), c5n = c5 < 0 ? T(-1) : T(1);
        th5 = c5 < 0 ? pi : T(0);
        n00 = c5n * (c4 * M00 + sn4 * M10);
        n10 = s4 * s5 * (sn4 * M00 - c4 * M10);
      } else {
        // c4 = s5 M02 / |s5|, s4 = s5 M12 / |s5|, (c5, s5) normalised by h5 = |(c5, |s5|)|.
        // th6 from N = (Rz4 Rx4 Rz5 Rx5)^T M = Rz(th6), its first column, scaled by |s5| h5 > 0
        // (atan2 does not care), so neither normalisation costs a division. N absorbs any
        // error of th4 and th5, so the pose stays exact.
        th4 = ik_atan2(s5 * M12, s5 * M02);
        th5 = ik_atan2(s5abs, c5);
        const T h5 = std::sqrt(s5sq + c5 * c5);
        n00 = c5 * s5 * (M02 * M00 + M12 * M10) + s4 * s5sq * M20;
        n10 = s4 * h5 * (M12 * M00 - M02 * M10);
      }
      const T th6 = ik_atan2(n10, n00);
      T q2 = th2 - L[1].theta_offset, q3 = th3 - L[2].theta_offset;
      const bool q2_ok = detail::wrap_into_limits(q2, seed[1], m.q_min[1], m.q_max[1]);
      const bool q3_ok = detail::wrap_into_limits(q3, seed[2], m.q_min[2], m.q_max[2]);
      const bool arm_ok = q1_ok && q2_ok && q3_ok;
      for (int wr = 0; wr < 2; ++wr) {
        if (singular && wr == 1) continue;
        if ((branches & (1u << (sh | el << 1 | wr << 2))) == 0) continue;
        // The wrist flip (th4 + pi, -th5, th6 + pi) gives the same rotation for +-pi/2 twists.
        IkSolution<T>& s = out[n++];
        s.q[0] = q1;
        s.q[1] = q2;
        s.q[2] = q3;
        s.q[3] = (wr ? th4 + pi : th4) - L[3].theta_offset;
        s.q[4] = (wr ? -th5 : th5) - L[4].theta_offset;
        s.q[5] = (wr ? th6 + pi : th6) - L[5].theta_offset;
        const bool q4_ok = detail::wrap_into_limits(s.q[3], seed[3], m.q_min[3], m.q_max[3]);
        const bool q5_ok = detail::wrap_into_limits(s.q[4], seed[4], m.q_min[4], m.q_max[4]);
        const bool q6_ok = detail::wrap_into_limits(s.q[5], seed[5], m.q_min[5], m.q_max[5]);
        const bool all_ok = arm_ok && q4_ok && q5_ok && q6_ok;
        s.in_limits = all_ok;
        s.arm_in_limits = arm_ok;
        s.branch = static_cast<uint8_t>(sh | (el << 1) | (wr << 2));
        s.wrist_singular = singular;
        s.wrist_sin = singular ? T(0) : s5abs;
        s.elbow_sin = sgam;
        s.shoulder_r = r0;
      }
    }
  }
  if (status) *status = ik_status(out, n);
  return n;
}

}  // namespace armfw
