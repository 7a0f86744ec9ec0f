// The speed law of the tracking loop: where the telescope should turn, given where the target
// was at the last exposure.
//
//   the target's angles -> an alpha-beta filter per axis -> its angular velocity w (feed-forward)
//   speed = w + e_now / time_constant, e_now the error extrapolated from the exposure to now,
//   bounded by max_speed; an error beyond jump_rad asks for a positioning instead.
//
// The time constant is, by default, twice the interval between frames (at least
// `min_time_constant_s`): the shortest that a loop of that rate approaches a step with without
// passing it (each frame removes at most half the error), so a fast loop is a tight one.
//
// No overshoot on a step: the filter treats an innovation larger than `gate_rad` plus what
// the current speed explains as a jump of the target, not a velocity (its velocity is not
// fed by it), so after a step the speed law is first order and approaches without passing. A
// second large innovation the same way is a change of speed: the velocity restarts from the
// last two positions (a trolley starting to move).
#pragma once

namespace sg::track {

struct ControllerOptions {
  double time_constant_s = 0;  // s; 0: twice the frame interval, at least min_time_constant_s
  double min_time_constant_s = 0.1;
  double max_speed = 0.5;  // rad/s
  double jump_rad = 0.03;
  // The filter of the target's angles: its velocity comes from frame-to-frame differences
  // that the tracker makes to ~0.03 mrad, so it needs little smoothing.
  double alpha = 0.85, beta = 0.5;
  double gate_rad = 0.004;  // innovations beyond this (and the speed's share) are steps
};

struct SpeedCommand {
  bool position = false;             // true: AUT_MakePositioning to the target instead
  double hz_speed = 0, v_speed = 0;  // rad/s
};

class PointingController {
 public:
  explicit PointingController(const ControllerOptions& options = {}) : o_(options) {}

  // The target seen at time t (s) at angles (hz, v) (rad, hz unwrapped by the caller), at
  // error (e_hz, e_v) = target - pointing at that exposure; `latency_s` from the exposure to
  // now. Returns the command to send now.
  SpeedCommand update(double t, double hz, double v, double e_hz, double e_v, double latency_s);
  // The target was lost: forget its motion (the motors are stopped by the caller).
  void reset();
  // The speeds last commanded.
  double hz_speed() const { return cmd_h_; }
  double v_speed() const { return cmd_v_; }

 private:
  struct Axis {
    double x = 0, w = 0, t = 0;
    bool init = false;
    bool stepped = false;  // the last innovation was taken for a step
    double step_dir = 0;
  };
  void filter(Axis& a, double z, double t) const;
  ControllerOptions o_;
  Axis h_, v_;
  double cmd_h_ = 0, cmd_v_ = 0;
  double t_last_ = 0, frame_dt_ = 0;  // the last frame's time and the interval before it
};

}  // namespace sg::track
