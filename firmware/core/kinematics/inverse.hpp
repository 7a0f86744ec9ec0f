// Closed-form inverse kinematics for 6R ortho-parallel arms with a spherical wrist (the class
// accepted by classify(), core/kinematics/classify.hpp). Every branch, no iteration, no heap.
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

// Shift q by 2*pi*k into the limits, nearest the seed; flags whether that succeeded.
template <class T>
bool wrap_into_limits(T& q, T seed, T lo, T hi) {
  const T tol = IkTolerance<T>::kLimit;
  // Nearest whole turn, rounded half away from zero like std::round, without its libm call and
  // the division (this runs for every joint of every branch: ~3k instructions per IK on the M4).
  // |x| stays far below 2^31: q and the seed are finite joint angles of a few turns at most.
  const T x = (q - seed) * (T(1) / kTwoPi<T>);
  const T turns = x >= 0 ? T(long(x + T(0.5))) : -T(long(T(0.5) - x));
  const T base = q - kTwoPi<T> * turns;
  if (base >= lo - tol && base <= hi + tol) {  // the shift nearest the seed is admissible
    q = base;
    return true;
  }
  bool found = false;
  T best = base, best_d = 0;
  for (int k = -2; k <= 2; ++k) {
    const T c = base + T(k) * kTwoPi<T>;
    if (c < lo - tol || c > hi + tol) continue;
    const T d = std::fabs(c - seed);
    if (!found || d < best_d) {
      found = true;
      best = c;
      best_d = d;
    }
  }
  q = best;
  return found;
}

template <class T>
Mat3<T> link_rotation_cs(const LinkParams<T>& l, T c, T s) {
  Mat3<T> r;
  r.m[0][0] = c;
  r.m[0][1] = -s * l.ca;
  r.m[0][2] = s * l.sa;
  r.m[1][0] = s;
  r.m[1][1] = c * l.ca;
  r.m[1][2] = -c * l.sa;
  r.m[2][0] = 0;
  r.m[2][1] = l.sa;
  r.m[2][2] = l.ca;
  return r;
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
  for (int k = 0; k < n; ++k) {
    if (!sol[k].in_limits) continue;
    T cost = 0;
    for (int i = 0; i < kMaxJoints; ++i) {
      const T w = weights ? weights[i] : T(1) / (m.v_max[i] * m.v_max[i]);
      const T d = sol[k].q[i] - (seed ? seed[i] : T(0));
      cost += w * d * d;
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
  using Tol = IkTolerance<T>;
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
  const LinkParams<T>* L = m.link;
  // Flange pose in link-0 coordinates, then the wrist centre (origin of frames 4 and 5).
  const Transform<T> T06 = inverse(m.base) * T_base_tcp * inverse(m.tool);
  const Vec3<T> c6{-L[5].a, -L[5].sa * L[5].d, -L[5].ca * L[5].d};
  const Vec3<T> pw = T06 * c6;

  const T s1 = L[0].sa, s3 = L[2].sa, s4 = L[3].sa, s5 = L[4].sa;
  const T a1 = L[0].a, a2 = L[1].a, a3 = L[2].a, d1 = L[0].d, d4 = L[3].d;
  const T h = L[1].d + L[2].d;
  const T A = std::fabs(a2), Lf = std::sqrt(a3 * a3 + d4 * d4);
  const T th_seed[3] = {seed[0] + L[0].theta_offset, seed[1] + L[1].theta_offset,
                        seed[3] + L[3].theta_offset};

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
  Mat3<T> Rx6;
  Rx6.m[1][1] = L[5].ca;
  Rx6.m[1][2] = L[5].sa;
  Rx6.m[2][1] = -L[5].sa;
  Rx6.m[2][2] = L[5].ca;
  const Mat3<T> R06x = T06.R * Rx6;
  int n = 0;
  for (int sh = 0; sh < 2; ++sh) {
    if ((branches & (0x55u << sh)) == 0) continue;  // no wanted branch has this shoulder
    const T r = sh == 0 ? r0 : -r0;
    if (sh == 1 && r0 == T(0) && !on_axis) continue;  // shoulder branches coincide
    T th1, c1, sn1;
    if (on_axis) {
      th1 = th_seed[0] + (sh == 0 ? T(0) : detail::kTwoPi<T> / 2);
      c1 = std::cos(th1);
      sn1 = std::sin(th1);
    } else {
      // th1 = atan2(py, px) - atan2(-s1 h, r); both vectors have length rho.
      const T ca = pw.x / rho, sa = pw.y / rho, cb = r / rho, sb = -s1 * h / rho;
      c1 = ca * cb + sa * sb;
      sn1 = sa * cb - ca * sb;
      th1 = std::atan2(sn1, c1);
    }
    // Planar 2-link in the joint-2 plane: (x1, y1) = e^{i th2} (a2 + Lf e^{i gamma}).
    const T x1 = r - a1, y1 = s1 * (pw.z - d1);
    const T D = std::sqrt(x1 * x1 + y1 * y1);
    const T outer = A + Lf - D, inner = D - std::fabs(A - Lf);
    if (outer < -Tol::kLength || inner < -Tol::kLength) continue;
    const T sg2 = (outer > 0 ? outer : T(0)) * (A + Lf + D) * (inner > 0 ? inner : T(0)) *
                  (D + std::fabs(A - Lf));
    T sgam = std::sqrt(sg2) / (2 * A * Lf);
    // Within kElbow of stretched/folded the reach error of merging the branches is
    // second order (~Lf kElbow^2): return one.
    if (sgam < Tol::kElbow) sgam = 0;
    T cgam = (D * D - A * A - Lf * Lf) / (2 * a2 * Lf);
    if (cgam > 1) cgam = 1;
    if (cgam < -1) cgam = -1;
    for (int el = 0; el < 2; ++el) {
      if (el == 1 && sgam == T(0)) continue;  // elbow branches coincide
      if ((branches & (0x11u << (sh | el << 1))) == 0) continue;
      const T hg = std::sqrt(cgam * cgam + sgam * sgam);
      const T cg = cgam / hg, sg = (el == 0 ? sgam : -sgam) / hg;
      const T c3 = cg * cphi - sg * sphi, sn3 = sg * cphi + cg * sphi;  // th3 = gamma + phi
      const T th3 = std::atan2(sn3, c3);
      T th2, c2, sn2;
      const T ex = a2 + Lf * cg, ey = Lf * sg, he = std::sqrt(ex * ex + ey * ey);
      if (D < Tol::kAxis || he < Tol::kAxis) {
        th2 = th_seed[1];
        c2 = std::cos(th2);
        sn2 = std::sin(th2);
      } else {
        const T cy = x1 / D, sy = y1 / D, ce = ex / he, se = ey / he;
        c2 = cy * ce + sy * se;
        sn2 = sy * ce - cy * se;
        th2 = std::atan2(sn2, c2);
      }
      // Wrist: M = R03^T R06 Rx(alpha6)^T = Rz(th4) Rx(alpha4) Rz(th5) Rx(alpha5) Rz(th6).
      const Mat3<T> R03 = detail::link_rotation_cs(L[0], c1, sn1) *
                          detail::link_rotation_cs(L[1], c2, sn2) *
                          detail::link_rotation_cs(L[2], c3, sn3);
      const Mat3<T> M = transpose(R03) * R06x;
      const T c5 = -s4 * s5 * M.m[2][2];
      const T s5abs = std::sqrt(M.m[0][2] * M.m[0][2] + M.m[1][2] * M.m[1][2]);
      const bool singular = s5abs < Tol::kWrist;
      T th4, th5, c4, sn4, c5n, sn5;
      if (singular) {
        th4 = th_seed[2];
        c4 = std::cos(th4);
        sn4 = std::sin(th4);
        th5 = std::atan2(T(0), c5);
        c5n = c5 < 0 ? T(-1) : T(1);
        sn5 = 0;
      } else {
        c4 = s5 * M.m[0][2] / s5abs;
        sn4 = s5 * M.m[1][2] / s5abs;
        th4 = std::atan2(sn4, c4);
        th5 = std::atan2(s5abs, c5);
        const T h5 = std::sqrt(s5abs * s5abs + c5 * c5);
        c5n = c5 / h5;
        sn5 = s5abs / h5;
      }
      // th6 from N = (Rz4 Rx4 Rz5 Rx5)^T M = Rz(th6): only its first column is needed. This
      // absorbs any error of th4 near the singularity, so the pose stays exact.
      const Mat3<T> Aw =
          detail::link_rotation_cs(L[3], c4, sn4) * detail::link_rotation_cs(L[4], c5n, sn5);
      const T n00 = Aw.m[0][0] * M.m[0][0] + Aw.m[1][0] * M.m[1][0] + Aw.m[2][0] * M.m[2][0];
      const T n10 = Aw.m[0][1] * M.m[0][0] + Aw.m[1][1] * M.m[1][0] + Aw.m[2][1] * M.m[2][0];
      const T th6 = std::atan2(n10, n00);
      for (int wr = 0; wr < 2; ++wr) {
        if (singular && wr == 1) continue;
        if ((branches & (1u << (sh | el << 1 | wr << 2))) == 0) continue;
        // The wrist flip (th4 + pi, -th5, th6 + pi) gives the same rotation for +-pi/2 twists.
        const T pi = detail::kTwoPi<T> / 2;
        const T th[kMaxJoints] = {
            th1, th2, th3, wr ? th4 + pi : th4, wr ? -th5 : th5, wr ? th6 + pi : th6};
        IkSolution<T>& s = out[n++];
        bool arm_ok = true, all_ok = true;
        for (int i = 0; i < kMaxJoints; ++i) {
          s.q[i] = th[i] - L[i].theta_offset;
          const bool in = detail::wrap_into_limits(s.q[i], seed[i], m.q_min[i], m.q_max[i]);
          all_ok = all_ok && in;
          if (i < 3) arm_ok = arm_ok && in;
        }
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
