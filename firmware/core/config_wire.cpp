#include "core/config_wire.hpp"

#include <pb_decode.h>

#include <cstdio>
#include <cstring>

namespace armfw {

void pose_to_wire(const Pose3& p, armlink_Pose* w) {
  w->has_position = true;
  w->position = {p.p[0], p.p[1], p.p[2]};
  w->has_orientation = true;
  w->orientation = {p.q[0], p.q[1], p.q[2], p.q[3]};
}

namespace {
Pose3 pose_from_wire(bool has, const armlink_Pose& w) {
  Pose3 p;
  if (!has) return p;
  if (w.has_position) {
    p.p[0] = w.position.x;
    p.p[1] = w.position.y;
    p.p[2] = w.position.z;
  }
  if (w.has_orientation) {
    p.q[0] = w.orientation.w;
    p.q[1] = w.orientation.x;
    p.q[2] = w.orientation.y;
    p.q[3] = w.orientation.z;
  }
  return p;
}
}  // namespace

void config_to_wire(const ArmConfig& in, armlink_ArmConfig* out) {
  *out = armlink_ArmConfig_init_zero;
  std::snprintf(out->arm_model, sizeof out->arm_model, "%s", in.arm_model);
  out->joints_count = in.joint_count;
  for (int i = 0; i < in.joint_count; ++i) {
    const JointConfig& j = in.joints[i];
    armlink_JointConfig& w = out->joints[i];
    w.has_dh = true;
    w.dh = {j.dh.a, j.dh.alpha, j.dh.d, j.dh.theta_offset};
    w.q_min = j.q_min;
    w.q_max = j.q_max;
    w.v_max = j.v_max;
    w.a_max = j.a_max;
    w.j_max = j.j_max;
    w.direction = j.direction;
    w.home = j.home;
    w.servo_zero = j.servo_zero;
    w.servo_center_us = j.servo_center_us;
    w.servo_us_per_rad = j.servo_us_per_rad;
    w.servo_min_us = j.servo_min_us;
    w.servo_max_us = j.servo_max_us;
  }
  out->has_base = true;
  pose_to_wire(in.base, &out->base);
  out->has_tool = true;
  pose_to_wire(in.tool, &out->tool);
  out->gripper_open_us = in.gripper_open_us;
  out->gripper_closed_us = in.gripper_closed_us;
  out->gripper_time_s = in.gripper_time_s;
  out->servo_rate_hz = in.servo_rate_hz;
  out->telemetry_period_ms = in.telemetry_period_ms;
  out->heartbeat_timeout_ms = in.heartbeat_timeout_ms;
}

bool config_from_blob(const uint8_t* blob, size_t n, ArmConfig* out) {
  static armlink_ArmConfig wire;
  wire = armlink_ArmConfig_init_zero;
  pb_istream_t in = pb_istream_from_buffer(blob, n);
  if (!pb_decode(&in, armlink_ArmConfig_fields, &wire)) return false;
  return config_from_wire(wire, out).ok;
}

ConfigError config_from_wire(const armlink_ArmConfig& in, ArmConfig* out) {
  ArmConfig c;
  std::snprintf(c.arm_model, sizeof c.arm_model, "%s", in.arm_model);
  if (in.joints_count != kMaxJoints) {
    ConfigError e;
    e.ok = false;
    e.reason = "need exactly 6 joints";
    std::snprintf(e.field, sizeof e.field, "joints");
    return e;
  }
  c.joint_count = uint8_t(in.joints_count);
  for (int i = 0; i < kMaxJoints; ++i) {
    const armlink_JointConfig& w = in.joints[i];
    JointConfig& j = c.joints[i];
    j.dh = {w.dh.a, w.dh.alpha, w.dh.d, w.dh.theta_offset};
    j.q_min = w.q_min;
    j.q_max = w.q_max;
    j.v_max = w.v_max;
    j.a_max = w.a_max;
    j.j_max = w.j_max;
    j.direction = w.direction;
    j.home = w.home;
    j.servo_zero = w.servo_zero;
    j.servo_center_us = w.servo_center_us;
    j.servo_us_per_rad = w.servo_us_per_rad;
    j.servo_min_us = w.servo_min_us;
    j.servo_max_us = w.servo_max_us;
  }
  c.base = pose_from_wire(in.has_base, in.base);
  c.tool = pose_from_wire(in.has_tool, in.tool);
  c.gripper_open_us = in.gripper_open_us;
  c.gripper_closed_us = in.gripper_closed_us;
  c.gripper_time_s = in.gripper_time_s;
  c.servo_rate_hz = uint16_t(in.servo_rate_hz > 65535 ? 65535 : in.servo_rate_hz);
  c.telemetry_period_ms = uint16_t(in.telemetry_period_ms > 65535 ? 65535 : in.telemetry_period_ms);
  c.heartbeat_timeout_ms =
      uint16_t(in.heartbeat_timeout_ms > 65535 ? 65535 : in.heartbeat_timeout_ms);
  const ConfigError e = validate(c);
  if (e.ok) *out = c;
  return e;
}

}  // namespace armfw
