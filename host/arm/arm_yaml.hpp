// Arm files (firmware/arms/*.yaml) <-> armfw::ArmConfig, through cv::FileStorage.
//
//   armfw::ArmConfig cfg = sg::arm::load_arm_yaml("firmware/arms/puma560.yaml");
//   sg::arm::save_arm_yaml(cfg, "out.yaml");                 // always the standard convention
//
// File layout (SI units, angles in radians):
//   model: "puma560"
//   convention: "standard"        # or "modified" (Craig): converted exactly to standard on load
//   joints:                       # six rows
//     - { a: 0., alpha: 1.5707963267948966, d: 0., theta_offset: 0.,
//         q_min: -2.79, q_max: 2.79, v_max: 2., a_max: 8., j_max: 80., home: 0.,
//         direction: 1., servo_zero: 0., servo_center_us: 1500., servo_us_per_rad: 636.62,
//         servo_min_us: 500., servo_max_us: 2500. }
//   base: { position: [0., 0., 0.], quaternion: [1., 0., 0., 0.] }   # T_base_link0
//   tool: { position: [0., 0., 0.], quaternion: [1., 0., 0., 0.] }   # T_flange_tcp
//   gripper: { open_us: 1000., closed_us: 2000., time_s: 0.5 }
//   servo_rate_hz: 50
//   telemetry_period_ms: 50
//   heartbeat_timeout_ms: 500
// a, alpha, d, q_min, q_max are required per joint; the rest default to armfw::JointConfig's.
// In the modified convention a row holds (a_{i-1}, alpha_{i-1}, d_i, theta_offset_i).
#pragma once

#include <string>

#include "core/arm_config.hpp"

namespace sg::arm {

// One D-H row in double precision (for the exact convention change).
struct DhRowD {
  double a = 0, alpha = 0, d = 0, theta_offset = 0;
};

// Modified (Craig: Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)) to standard
// (Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)). Exact: the flange frame and the joint variables are
// unchanged; the first row's Rx(alpha_0) Tx(a_0) moves into the base transform, which is
// right-multiplied into base_p (m) / base_q (w, x, y, z) in place; the last standard row gets
// a = alpha = 0.
void modified_to_standard(DhRowD rows[armfw::kMaxJoints], double base_p[3], double base_q[4]);

// Reads and validates (armfw::validate) an arm file. Throws std::runtime_error
// ("<path>: <field>: <reason>") on a missing file, a missing field or an invalid value.
armfw::ArmConfig load_arm_yaml(const std::string& path);

// Writes cfg in the standard convention. Throws std::runtime_error if the file cannot be written.
void save_arm_yaml(const armfw::ArmConfig& cfg, const std::string& path);

}  // namespace sg::arm
