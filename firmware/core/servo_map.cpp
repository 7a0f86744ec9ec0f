#include "core/servo_map.hpp"

namespace armfw {

float joint_to_pulse(const JointConfig& j, float q) {
  const float p = j.servo_center_us + j.direction * j.servo_us_per_rad * (q - j.servo_zero);
  if (!(p >= j.servo_min_us)) return j.servo_min_us;  // also catches NaN
  if (p > j.servo_max_us) return j.servo_max_us;
  return p;
}

float pulse_to_joint(const JointConfig& j, float pulse_us) {
  float p = pulse_us;
  if (!(p >= j.servo_min_us)) p = j.servo_min_us;
  if (p > j.servo_max_us) p = j.servo_max_us;
  return j.servo_zero + (p - j.servo_center_us) / (j.direction * j.servo_us_per_rad);
}

float gripper_pulse(const ArmConfig& c, bool closed) {
  return closed ? c.gripper_closed_us : c.gripper_open_us;
}

void map_servos(const ArmConfig& c, const float q[kMaxJoints], bool gripper_closed,
                float pulse_us[kServoChannels]) {
  for (int i = 0; i < kMaxJoints; ++i) pulse_us[i] = joint_to_pulse(c.joints[i], q[i]);
  pulse_us[kMaxJoints] = gripper_pulse(c, gripper_closed);
}

}  // namespace armfw
