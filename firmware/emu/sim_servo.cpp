#include "sim_servo.hpp"

#include <cmath>

#include "core/servo_map.hpp"

namespace armfw::emu {

void SimServos::command(const float pulse_us[kServoChannels]) {
  for (int i = 0; i < cfg_.joint_count; ++i) {
    if (pulse_us[i] <= 0) continue;
    target_[i] = pulse_to_joint(cfg_.joints[i], pulse_us[i]);
    if (!started_) q_[i] = lagged_[i] = target_[i];  // powered up in place
  }
  started_ = true;
}

void SimServos::step(float dt) {
  if (!started_) return;
  const float alpha = dt / (p_.tau_s + dt);
  for (int i = 0; i < cfg_.joint_count; ++i) {
    // Slew-limited internal position, then the first-order lag of the mechanics.
    const float err = target_[i] - lagged_[i];
    const float max_step = p_.slew_rad_s * dt;
    lagged_[i] += std::fabs(err) <= max_step ? err : std::copysign(max_step, err);
    q_[i] += alpha * (lagged_[i] - q_[i]);
  }
}

}  // namespace armfw::emu
