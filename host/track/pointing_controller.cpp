#include "track/pointing_controller.hpp"

#include <algorithm>
#include <cmath>

namespace sg::track {

void PointingController::filter(Axis& a, double z, double t) const {
  if (!a.init) {
    a = Axis{};
    a.x = z;
    a.t = t;
    a.init = true;
    return;
  }
  const double dt = t - a.t;
  if (dt <= 0) return;
  const double xp = a.x + a.w * dt, r = z - xp;
  a.t = t;
  if (std::abs(r) > o_.gate_rad + 0.5 * std::abs(a.w) * dt) {
    if (a.stepped && (r > 0) == (a.step_dir > 0)) {
      // Two large innovations the same way: the target changed its speed, not its place.
      a.w = (z - a.x) / dt;
      a.x = z;
      a.stepped = false;
      return;
    }
    a.x = z;  // a step: the position jumps, the velocity is not fed by it
    a.stepped = true;
    a.step_dir = r;
    return;
  }
  a.stepped = false;
  a.x = xp + o_.alpha * r;
  a.w += o_.beta * r / dt;
}

SpeedCommand PointingController::update(double t, double hz, double v, double e_hz, double e_v,
                                        double latency_s) {
  SpeedCommand c;
  if (t > t_last_ && t_last_ > 0) frame_dt_ = t - t_last_;
  t_last_ = t;
  filter(h_, hz, t);
  filter(v_, v, t);
  if (std::hypot(e_hz, e_v) > o_.jump_rad) {
    c.position = true;
    cmd_h_ = cmd_v_ = 0;
    return c;
  }
  // Since the exposure the target moved at w, the telescope at the speed last commanded.
  const double eh = e_hz + latency_s * (h_.w - cmd_h_), ev = e_v + latency_s * (v_.w - cmd_v_);
  const double tau =
      o_.time_constant_s > 0 ? o_.time_constant_s : std::max(o_.min_time_constant_s, 2 * frame_dt_);
  cmd_h_ = std::clamp(h_.w + eh / tau, -o_.max_speed, o_.max_speed);
  cmd_v_ = std::clamp(v_.w + ev / tau, -o_.max_speed, o_.max_speed);
  c.hz_speed = cmd_h_;
  c.v_speed = cmd_v_;
  return c;
}

void PointingController::reset() {
  h_ = {};
  v_ = {};
  cmd_h_ = cmd_v_ = 0;
  t_last_ = frame_dt_ = 0;
}

}  // namespace sg::track
