#include "axis.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sg::station_emu {

constexpr double kTwoPi = 2 * std::numbers::pi;

double wrap_2pi(double a) {
  a = std::fmod(a, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a >= kTwoPi ? 0.0 : a;
}

double angle_diff(double a, double b) {
  double d = std::fmod(a - b, kTwoPi);
  if (d > std::numbers::pi) d -= kTwoPi;
  if (d <= -std::numbers::pi) d += kTwoPi;
  return d;
}

Axis::Axis(double angle, const AxisLimits& limits) : lim_(limits), angle_(wrap_2pi(angle)) {}

void Axis::hold() {
  mode_ = Mode::hold;
}
void Axis::stop_now() {
  mode_ = Mode::hold;
  vel_ = 0;
}
void Axis::position_to(double target) {
  mode_ = Mode::position;
  target_ = wrap_2pi(target);
  arrived_ = false;
}
void Axis::velocity_to(double speed) {
  mode_ = Mode::velocity;
  v_cmd_ = std::clamp(speed, -lim_.max_speed, lim_.max_speed);
}

void Axis::step(double dt) {
  while (dt > 1e-12) {
    const double h = std::min(dt, 1e-3);
    substep(h);
    dt -= h;
  }
}

void Axis::substep(double h) {
  const double dv = lim_.max_accel * h;
  double want = 0;
  switch (mode_) {
    case Mode::hold:
      want = 0;
      break;
    case Mode::velocity:
      want = v_cmd_;
      break;
    case Mode::position: {
      const double e = angle_diff(target_, angle_);
      if (arrived_ || (std::fabs(e) < 1e-7 && std::fabs(vel_) <= dv)) {
        angle_ = target_;
        vel_ = 0;
        arrived_ = true;
        return;
      }
      // The speed from which a full-rate deceleration in steps of h stops exactly at the
      // target (v^2 / a + v h = 2 |e|; sqrt(2 a |e|) as h -> 0), but not more than the
      // remaining way in one step.
      const double a = lim_.max_accel;
      const double brake = 0.5 * a * (std::sqrt(h * h + 8 * std::fabs(e) / a) - h);
      want = std::copysign(std::min({lim_.max_speed, brake, std::fabs(e) / h}), e);
      break;
    }
  }
  vel_ = std::clamp(want, vel_ - dv, vel_ + dv);
  angle_ = wrap_2pi(angle_ + vel_ * h);
}

}  // namespace sg::station_emu
