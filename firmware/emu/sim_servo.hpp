// Simulated hobby servos: each follows its pulse-width command with a slew-rate limit and a
// first-order lag, so the emulator's telemetry is a plant response, not an echo.
#pragma once

#include "core/arm_config.hpp"
#include "core/hal.hpp"

namespace armfw::emu {

class SimServos {
 public:
  struct Params {
    float slew_rad_s = 6.0f;  // a typical metal-gear servo: ~60 deg per 0.17 s
    float tau_s = 0.03f;      // first-order response time constant
  };

  SimServos() = default;
  explicit SimServos(Params p) : p_(p) {}

  // The configuration that maps pulses back to angles (the same the firmware uses).
  void configure(const ArmConfig& cfg) { cfg_ = cfg; }
  // Latest pulse widths; 0 = output off (the servo keeps its position).
  void command(const float pulse_us[kServoChannels]);
  // Advances the plant by dt seconds.
  void step(float dt);
  const float* positions() const { return q_; }
  bool started() const { return started_; }

 private:
  Params p_;
  ArmConfig cfg_;
  float target_[kMaxJoints] = {};
  float q_[kMaxJoints] = {};
  float lagged_[kMaxJoints] = {};
  bool started_ = false;
};

}  // namespace armfw::emu
