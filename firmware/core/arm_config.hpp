// The arm's configuration as the firmware holds it: fixed-size, plain data, SI units.
//
// D-H convention: *standard* (distal) Denavit-Hartenberg, as in Craig's "classic" form used by
// Corke's DHRobot: link i transform = Rz(theta_i) * Tz(d_i) * Tx(a_i) * Rx(alpha_i), with
// theta_i = q_i + theta_offset_i. The joint variable q_i is what limits, homes, trajectories and
// telemetry speak of. (The modified convention is converted exactly on the host.)
//
// Servo mapping: pulse_us = servo_center_us + direction * servo_us_per_rad * (q - servo_zero),
// clamped to [servo_min_us, servo_max_us].
#pragma once

#include <cstdint>

namespace armfw {

constexpr int kMaxJoints = 6;
// Bounds of the host watchdog (heartbeat_timeout_ms, in the configuration and in Hello). 50 ms
// is two frames at 115200 baud plus a tick: anything shorter trips on a single long frame.
// 10 s is the longest a silent host may leave a moving arm unwatched.
constexpr uint32_t kMinHeartbeatTimeoutMs = 50;
constexpr uint32_t kMaxHeartbeatTimeoutMs = 10000;

struct DhRow {
  float a = 0, alpha = 0, d = 0, theta_offset = 0;
};

struct JointConfig {
  DhRow dh;
  float q_min = -3.0f, q_max = 3.0f;  // rad
  float v_max = 1.0f;                 // rad/s
  float a_max = 4.0f;                 // rad/s^2
  float j_max = 40.0f;                // rad/s^3
  float direction = 1.0f;             // +1 / -1: servo sense (mapping only)
  float home = 0.0f;                  // rad
  float servo_zero = 0.0f;            // rad
  float servo_center_us = 1500.0f;
  float servo_us_per_rad = 636.62f;  // 2000 us over pi rad
  float servo_min_us = 500.0f;
  float servo_max_us = 2500.0f;
};

struct Pose3 {  // position (m) + unit quaternion (w, x, y, z)
  float p[3] = {0, 0, 0};
  float q[4] = {1, 0, 0, 0};
};

struct ArmConfig {
  char arm_model[24] = "unconfigured";
  uint8_t joint_count = 6;
  JointConfig joints[kMaxJoints];
  Pose3 base;  // T_base_link0
  Pose3 tool;  // T_flange_tcp
  float gripper_open_us = 1000.0f;
  float gripper_closed_us = 2000.0f;
  float gripper_time_s = 0.5f;
  uint16_t servo_rate_hz = 50;
  uint16_t telemetry_period_ms = 50;
  uint16_t heartbeat_timeout_ms = 500;
};

// Why a configuration was refused. `field` names the offending field ("joints[2].q_min").
struct ConfigError {
  bool ok = true;
  char field[40] = {0};
  const char* reason = "";
};

// Checks ranges and consistency (limits ordered, home inside limits, positive dynamics,
// servo pulses ordered, rates in range, unit quaternions). Does not check the kinematic class.
ConfigError validate(const ArmConfig& cfg);

// A usable default so the emulator and a freshly flashed board answer before any SetConfig:
// the StereoGrasp desktop arm (firmware/arms/desktop6.yaml holds the same numbers).
ArmConfig default_arm_config();

}  // namespace armfw
