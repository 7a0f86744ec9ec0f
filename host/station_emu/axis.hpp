// One motorised axis of the emulated instrument (Hz or V): angle on a full circle, speed and
// acceleration limited, in one of three modes:
//   hold      decelerate at the acceleration limit to a standstill, then stay
//   position  go to a target angle by the shorter way, time-optimally (accelerate, cruise at
//             max_speed, decelerate), arriving at rest
//   velocity  follow a commanded speed (MOT_SetVelocity), changing speed at most max_accel
// Integrated in steps of at most 1 ms.
#pragma once

namespace sg::station_emu {

struct AxisLimits {
  double max_speed = 3.14159265358979;  // rad/s: 200 gon/s
  double max_accel = 6.28318530717959;  // rad/s^2: 400 gon/s^2
};

class Axis {
 public:
  Axis(double angle, const AxisLimits& limits);

  void hold();      // decelerate to rest
  void stop_now();  // rest at once (MOT_SHUTDOWN)
  void position_to(double target);
  void velocity_to(double speed);  // clamped to +- max_speed

  void step(double dt);

  double angle() const { return angle_; }  // [0, 2 pi)
  double velocity() const { return vel_; }
  bool at_rest() const { return vel_ == 0.0; }
  bool arrived() const { return mode_ == Mode::position && arrived_; }
  const AxisLimits& limits() const { return lim_; }

 private:
  void substep(double dt);
  enum class Mode { hold, position, velocity };
  AxisLimits lim_;
  Mode mode_ = Mode::hold;
  double angle_ = 0, vel_ = 0, target_ = 0, v_cmd_ = 0;
  bool arrived_ = false;
};

// a - b wrapped to (-pi, pi].
double angle_diff(double a, double b);
// An angle wrapped to [0, 2 pi).
double wrap_2pi(double a);

}  // namespace sg::station_emu
