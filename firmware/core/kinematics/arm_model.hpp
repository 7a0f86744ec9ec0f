// The arm's kinematic model in the working scalar, built from an ArmConfig, and forward
// kinematics for the flange and the TCP.
//
// Convention (see core/arm_config.hpp): standard D-H, link i = Rz(q_i + theta_offset_i) Tz(d_i)
// Tx(a_i) Rx(alpha_i). Twist angles within 1e-4 rad of a multiple of pi/2 are snapped to it
// exactly (their cosine/sine become exact 0/+-1), so a float table gives an exact model.
//
//   armfw::ArmModel<double> m;
//   if (!m.load(cfg)) ...;                       // non-finite numbers or joint_count != 6
//   armfw::Transform<double> T_base_tcp = armfw::fk_tcp(m, q);
#pragma once

#include <cmath>

#include "core/arm_config.hpp"
#include "core/kinematics/transform.hpp"

namespace armfw {

template <class T>
struct LinkParams {
  T a = 0, d = 0, ca = 1, sa = 0, theta_offset = 0;
  T alpha = 0;
};

template <class T>
struct ArmModel {
  LinkParams<T> link[kMaxJoints];
  T q_min[kMaxJoints] = {}, q_max[kMaxJoints] = {};
  T v_max[kMaxJoints] = {}, a_max[kMaxJoints] = {}, j_max[kMaxJoints] = {};
  Transform<T> base;  // T_base_link0
  Transform<T> tool;  // T_flange_tcp

  bool load(const ArmConfig& cfg);
};

namespace detail {

constexpr double kPiD = 3.14159265358979323846;

// alpha snapped to k*pi/2 when within tol; k in 0..3 returned through quarter (-1 = not snapped).
template <class T>
void snap_twist(double alpha, T& a_out, T& ca, T& sa, int& quarter) {
  const double k = std::round(alpha / (kPiD / 2));
  quarter = -1;
  if (std::fabs(alpha - k * (kPiD / 2)) < 1e-4) {
    const int q = ((static_cast<int>(k) % 4) + 4) % 4;
    quarter = q;
    const T cs[4] = {1, 0, -1, 0}, sn[4] = {0, 1, 0, -1};
    ca = cs[q];
    sa = sn[q];
    a_out = static_cast<T>(k * (kPiD / 2));
    return;
  }
  a_out = static_cast<T>(alpha);
  ca = std::cos(a_out);
  sa = std::sin(a_out);
}

template <class T>
Transform<T> pose_to_transform(const Pose3& p) {
  Transform<T> t;
  t.R = to_matrix(Quat<T>{p.q[0], p.q[1], p.q[2], p.q[3]});
  t.p = {p.p[0], p.p[1], p.p[2]};
  return t;
}

}  // namespace detail

template <class T>
bool ArmModel<T>::load(const ArmConfig& cfg) {
  if (cfg.joint_count != kMaxJoints) return false;
  for (int i = 0; i < kMaxJoints; ++i) {
    const JointConfig& j = cfg.joints[i];
    int quarter;
    detail::snap_twist<T>(j.dh.alpha, link[i].alpha, link[i].ca, link[i].sa, quarter);
    link[i].a = j.dh.a;
    link[i].d = j.dh.d;
    link[i].theta_offset = j.dh.theta_offset;
    q_min[i] = j.q_min;
    q_max[i] = j.q_max;
    v_max[i] = j.v_max;
    a_max[i] = j.a_max;
    j_max[i] = j.j_max;
    if (!std::isfinite(link[i].a) || !std::isfinite(link[i].d) || !std::isfinite(link[i].alpha) ||
        !std::isfinite(link[i].theta_offset))
      return false;
  }
  base = detail::pose_to_transform<T>(cfg.base);
  tool = detail::pose_to_transform<T>(cfg.tool);
  return true;
}

// Link transform T_{i-1}_i for joint variable q.
template <class T>
Transform<T> link_transform(const LinkParams<T>& l, T q) {
  const T th = q + l.theta_offset;
  const T c = std::cos(th), s = std::sin(th);
  Transform<T> t;
  t.R.m[0][0] = c;
  t.R.m[0][1] = -s * l.ca;
  t.R.m[0][2] = s * l.sa;
  t.R.m[1][0] = s;
  t.R.m[1][1] = c * l.ca;
  t.R.m[1][2] = -c * l.sa;
  t.R.m[2][0] = 0;
  t.R.m[2][1] = l.sa;
  t.R.m[2][2] = l.ca;
  t.p = {l.a * c, l.a * s, l.d};
  return t;
}

// T_link0_flange (no base, no tool).
template <class T>
Transform<T> fk_chain(const ArmModel<T>& m, const T q[kMaxJoints]) {
  Transform<T> t = link_transform(m.link[0], q[0]);
  for (int i = 1; i < kMaxJoints; ++i) t = t * link_transform(m.link[i], q[i]);
  return t;
}

// T_base_flange.
template <class T>
Transform<T> fk_flange(const ArmModel<T>& m, const T q[kMaxJoints]) {
  return m.base * fk_chain(m, q);
}

// T_base_tcp.
template <class T>
Transform<T> fk_tcp(const ArmModel<T>& m, const T q[kMaxJoints]) {
  return m.base * fk_chain(m, q) * m.tool;
}

}  // namespace armfw
