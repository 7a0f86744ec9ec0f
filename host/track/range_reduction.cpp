#include "track/range_reduction.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sg::track {

namespace {

double wrap_pi(double a) {
  constexpr double kPi = std::numbers::pi;
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

}  // namespace

void RangeReducer::add_point(double t, double hz, double v, double s) {
  if (!pts_.empty() && t < pts_.back().t) pts_.clear();  // time went back: a new track
  pts_.push_back({t, hz * std::sin(v), v, s, hz});
  while (!pts_.empty() && pts_.front().t < t - o_.window_s) pts_.pop_front();
}

double RangeReducer::slope(double t, double hz, double v, double& dir_h, double& dir_v) {
  dir_h = 1;
  dir_v = 0;
  while (!pts_.empty() && pts_.front().t < t - o_.window_s) pts_.pop_front();
  const size_t n = pts_.size();
  if (n < 3) return 0;
  double ma = 0, mb = 0;
  for (const Point& p : pts_) {
    ma += p.a;
    mb += p.b;
  }
  ma /= double(n);
  mb /= double(n);
  double caa = 0, cab = 0, cbb = 0;
  for (const Point& p : pts_) {
    caa += (p.a - ma) * (p.a - ma);
    cab += (p.a - ma) * (p.b - mb);
    cbb += (p.b - mb) * (p.b - mb);
  }
  // The principal direction of the angular motion (largest eigenvector of the 2x2 scatter).
  const double th = 0.5 * std::atan2(2 * cab, caa - cbb);
  dir_h = std::cos(th);
  dir_v = std::sin(th);
  // s(q) = c0 + c1 q + c2 q^2 with q from the point where the slope is wanted (the tracked
  // point at the exposure): its slope there is c1. The range along a track is curved (a
  // straight rail seen side-on: s = sqrt(d^2 + y^2)), so a straight line over the window
  // would give the slope of the window's middle. Ridge terms shrink c1, c2 towards 0 when the
  // points span less than shrink_rad (a standstill).
  const Point& last = pts_.back();
  const double a0 = last.a + wrap_pi(hz - last.hz) * std::sin(v), b0 = v;
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const Point& p : pts_) {
    const double q = dir_h * (p.a - a0) + dir_v * (p.b - b0);
    const Eigen::Vector3d x(1.0, q, q * q);
    N += x * x.transpose();
    rhs += x * (p.s - last.s);
  }
  const double l2 = o_.shrink_rad * o_.shrink_rad;
  N(1, 1) += double(n) * l2;
  N(2, 2) += double(n) * l2 * l2;
  return N.ldlt().solve(rhs)(1);
}

std::optional<ReducedRange> RangeReducer::reduce(const std::vector<RangeReading>& readings,
                                                 double hz_e, double v_e, double t, double dhz,
                                                 double dv) {
  if (readings.empty() || int(readings.size()) < o_.min_readings) return std::nullopt;
  ReducedRange r;
  double dh = 1, dv_dir = 0;
  r.slope = slope(t, hz_e + dhz, v_e + dv, dh, dv_dir);
  // From the line of sight to the tracked point on the face.
  double face = 1;
  switch (o_.face) {
    case Face::plumb:
      face = std::sin(v_e) * std::cos(dhz) / std::sin(v_e + dv);
      break;
    case Face::sight:
      face = std::cos(std::hypot(dhz * std::sin(v_e), dv));
      break;
    case Face::any:
      break;
  }
  std::vector<double> s;
  s.reserve(readings.size());
  for (const RangeReading& k : readings) {
    const double da = wrap_pi(hz_e - k.hz) * std::sin(v_e), db = v_e - k.v;
    if (std::hypot(da, db) > o_.max_turn_rad) {
      ++r.dropped;
      continue;
    }
    s.push_back((k.s + r.slope * (dh * da + dv_dir * db)) * face);
  }
  if (s.empty() || int(s.size()) < o_.min_readings) return std::nullopt;
  std::vector<double> sorted = s;
  std::sort(sorted.begin(), sorted.end());
  const size_t m = sorted.size();
  const double median = m % 2 ? sorted[m / 2] : 0.5 * (sorted[m / 2 - 1] + sorted[m / 2]);
  double sum = 0, sum2 = 0;
  for (const double x : s) {
    if (std::abs(x - median) > o_.outlier_m) {
      ++r.dropped;
      continue;
    }
    ++r.used;
    sum += x;
    sum2 += x * x;
  }
  if (r.used < o_.min_readings) return std::nullopt;
  r.s = sum / r.used;
  if (r.used > 1) {
    const double var = std::max(0.0, (sum2 - r.used * r.s * r.s) / (r.used - 1));
    r.sigma = std::sqrt(var / r.used);
  }
  return r;
}

}  // namespace sg::track
