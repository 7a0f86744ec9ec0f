// Rigid transforms for the firmware core: a 3x3 rotation plus a translation, value types,
// templated on the scalar (double on the host, float on the MCU). No heap, <cmath> only.
//
//   Transform<T> T_a_b;            // maps b-coordinates to a: x_a = R * x_b + p
//   Transform<T> T_a_c = T_a_b * T_b_c;
//   Quat<T> q = to_quat(T_a_b.R);  // (w, x, y, z), w >= 0
#pragma once

#include <cmath>

namespace armfw {

template <class T>
struct Vec3 {
  T x = 0, y = 0, z = 0;
  T& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  T operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};

template <class T>
Vec3<T> operator+(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T>
Vec3<T> operator-(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
Vec3<T> operator*(T s, const Vec3<T>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class T>
T dot(const Vec3<T>& a, const Vec3<T>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T>
Vec3<T> cross(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T>
T norm(const Vec3<T>& a) {
  return std::sqrt(dot(a, a));
}

// Row-major 3x3 matrix.
template <class T>
struct Mat3 {
  T m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  T* operator[](int r) { return m[r]; }
  const T* operator[](int r) const { return m[r]; }
};

template <class T>
Mat3<T> operator*(const Mat3<T>& a, const Mat3<T>& b) {
  Mat3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
  return r;
}
template <class T>
Vec3<T> operator*(const Mat3<T>& a, const Vec3<T>& v) {
  return {a.m[0][0] * v.x + a.m[0][1] * v.y + a.m[0][2] * v.z,
          a.m[1][0] * v.x + a.m[1][1] * v.y + a.m[1][2] * v.z,
          a.m[2][0] * v.x + a.m[2][1] * v.y + a.m[2][2] * v.z};
}
template <class T>
Mat3<T> transpose(const Mat3<T>& a) {
  Mat3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[j][i];
  return r;
}

template <class T>
struct Transform {
  Mat3<T> R;
  Vec3<T> p;
};

template <class T>
Transform<T> operator*(const Transform<T>& a, const Transform<T>& b) {
  return {a.R * b.R, a.R * b.p + a.p};
}
template <class T>
Vec3<T> operator*(const Transform<T>& a, const Vec3<T>& v) {
  return a.R * v + a.p;
}
template <class T>
Transform<T> inverse(const Transform<T>& a) {
  const Mat3<T> Rt = transpose(a.R);
  return {Rt, T(-1) * (Rt * a.p)};
}

// Unit quaternion (w, x, y, z).
template <class T>
struct Quat {
  T w = 1, x = 0, y = 0, z = 0;
};

template <class T>
Mat3<T> to_matrix(const Quat<T>& q0) {
  const T n = std::sqrt(q0.w * q0.w + q0.x * q0.x + q0.y * q0.y + q0.z * q0.z);
  const T w = q0.w / n, x = q0.x / n, y = q0.y / n, z = q0.z / n;
  Mat3<T> r;
  r.m[0][0] = 1 - 2 * (y * y + z * z);
  r.m[0][1] = 2 * (x * y - w * z);
  r.m[0][2] = 2 * (x * z + w * y);
  r.m[1][0] = 2 * (x * y + w * z);
  r.m[1][1] = 1 - 2 * (x * x + z * z);
  r.m[1][2] = 2 * (y * z - w * x);
  r.m[2][0] = 2 * (x * z - w * y);
  r.m[2][1] = 2 * (y * z + w * x);
  r.m[2][2] = 1 - 2 * (x * x + y * y);
  return r;
}

// Shepperd's method: numerically stable for every rotation. Returns w >= 0.
template <class T>
Quat<T> to_quat(const Mat3<T>& r) {
  const T tr = r.m[0][0] + r.m[1][1] + r.m[2][2];
  Quat<T> q;
  if (tr > r.m[0][0] && tr > r.m[1][1] && tr > r.m[2][2]) {
    const T s = std::sqrt(tr + 1) * 2;
    q = {s / 4, (r.m[2][1] - r.m[1][2]) / s, (r.m[0][2] - r.m[2][0]) / s,
         (r.m[1][0] - r.m[0][1]) / s};
  } else if (r.m[0][0] >= r.m[1][1] && r.m[0][0] >= r.m[2][2]) {
    const T s = std::sqrt(1 + r.m[0][0] - r.m[1][1] - r.m[2][2]) * 2;
    q = {(r.m[2][1] - r.m[1][2]) / s, s / 4, (r.m[0][1] + r.m[1][0]) / s,
         (r.m[0][2] + r.m[2][0]) / s};
  } else if (r.m[1][1] >= r.m[2][2]) {
    const T s = std::sqrt(1 + r.m[1][1] - r.m[0][0] - r.m[2][2]) * 2;
    q = {(r.m[0][2] - r.m[2][0]) / s, (r.m[0][1] + r.m[1][0]) / s, s / 4,
         (r.m[1][2] + r.m[2][1]) / s};
  } else {
    const T s = std::sqrt(1 + r.m[2][2] - r.m[0][0] - r.m[1][1]) * 2;
    q = {(r.m[1][0] - r.m[0][1]) / s, (r.m[0][2] + r.m[2][0]) / s, (r.m[1][2] + r.m[2][1]) / s,
         s / 4};
  }
  if (q.w < 0) q = {-q.w, -q.x, -q.y, -q.z};
  return q;
}

// Angle of the rotation a^T b (rad, 0..pi), accurate also for tiny angles.
template <class T>
T rotation_distance(const Mat3<T>& a, const Mat3<T>& b) {
  const Mat3<T> d = transpose(a) * b;
  const Vec3<T> v{d.m[2][1] - d.m[1][2], d.m[0][2] - d.m[2][0], d.m[1][0] - d.m[0][1]};
  const T c = d.m[0][0] + d.m[1][1] + d.m[2][2] - 1;
  return std::atan2(norm(v), c);
}

// Spherical linear interpolation, shortest arc; s in [0, 1].
template <class T>
Quat<T> slerp(const Quat<T>& a, Quat<T> b, T s) {
  T c = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
  if (c < 0) {
    b = {-b.w, -b.x, -b.y, -b.z};
    c = -c;
  }
  T ka = 1 - s, kb = s;
  if (c < T(0.9995)) {
    const T th = std::acos(c), sn = std::sin(th);
    ka = std::sin((1 - s) * th) / sn;
    kb = std::sin(s * th) / sn;
  }
  Quat<T> r{ka * a.w + kb * b.w, ka * a.x + kb * b.x, ka * a.y + kb * b.y, ka * a.z + kb * b.z};
  const T n = std::sqrt(r.w * r.w + r.x * r.x + r.y * r.y + r.z * r.z);
  return {r.w / n, r.x / n, r.y / n, r.z / n};
}

// Angle between two unit quaternions' rotations (rad, 0..pi).
template <class T>
T quat_angle(const Quat<T>& a, const Quat<T>& b) {
  T c = std::fabs(a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z);
  if (c > 1) c = 1;
  return 2 * std::acos(c);
}

}  // namespace armfw
