// Joint angles -> servo pulse widths, and the servo output rate.
//
//   pulse_us = servo_center_us + direction * servo_us_per_rad * (q - servo_zero),
//   clamped to [servo_min_us, servo_max_us]                      (core/arm_config.hpp)
//
//   armfw::ServoClock clock(cfg.servo_rate_hz);
//   every 1 ms control tick:  if (clock.tick()) { map_servos(cfg, q_cmd, closed, pulses);
//   hal.set_servo_pulses(pulses); }
//
// The 1 kHz interpolation is sampled at the servo rate (50..333 Hz): ServoClock spreads the
// frames evenly over the 1 ms ticks (an accumulator, so e.g. 333 Hz gives frames 3 or 4 ms
// apart, 333 per second on average).
#pragma once

#include <cstdint>

#include "core/arm_config.hpp"
#include "core/hal.hpp"

namespace armfw {

// Pulse width (us) for joint angle q (rad), clamped to the servo's range.
float joint_to_pulse(const JointConfig& j, float q);

// Joint angle (rad) a pulse width stands for (inverse of joint_to_pulse inside the range; the
// pulse is clamped to the range first). Used by the emulator's simulated servos.
float pulse_to_joint(const JointConfig& j, float pulse_us);

// Gripper pulse width for open / closed.
float gripper_pulse(const ArmConfig& c, bool closed);

// All servo channels: 0..5 joints, 6 gripper (kServoChannels).
void map_servos(const ArmConfig& c, const float q[kMaxJoints], bool gripper_closed,
                float pulse_us[kServoChannels]);

class ServoClock {
 public:
  static constexpr uint16_t kMinHz = 50, kMaxHz = 333, kTickHz = 1000;

  explicit ServoClock(uint16_t rate_hz = kMinHz) { set_rate(rate_hz); }

  // Clamps to [50, 333] Hz. The next tick() emits a frame.
  void set_rate(uint16_t rate_hz) {
    rate_ = rate_hz < kMinHz ? kMinHz : (rate_hz > kMaxHz ? kMaxHz : rate_hz);
    acc_ = kTickHz - rate_;
  }
  uint16_t rate() const { return rate_; }

  // One 1 ms control tick; true when a servo frame is due on this tick.
  bool tick() {
    acc_ += rate_;
    if (acc_ < kTickHz) return false;
    acc_ -= kTickHz;
    return true;
  }

 private:
  uint16_t rate_ = kMinHz;
  uint32_t acc_ = 0;
};

}  // namespace armfw
