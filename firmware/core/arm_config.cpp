#include "core/arm_config.hpp"

#include <cmath>
#include <cstdio>

namespace armfw {
namespace {

ConfigError fail(const char* reason, const char* field, int index = -1) {
  ConfigError e;
  e.ok = false;
  e.reason = reason;
  if (index >= 0) {
    std::snprintf(e.field, sizeof e.field, "joints[%d].%s", index, field);
  } else {
    std::snprintf(e.field, sizeof e.field, "%s", field);
  }
  return e;
}

// Servo pulse range any hobby servo accepts; the frame offsets bound a desk-sized cell.
constexpr float kMinPulseUs = 200.0f, kMaxPulseUs = 3000.0f;
constexpr float kMaxFrameOffsetM = 10.0f;

bool finite(float v) {
  return std::isfinite(v);
}

bool unit_quat(const float q[4]) {
  const float n = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  return finite(n) && std::fabs(n - 1.0f) < 1e-3f;
}

}  // namespace

ConfigError validate(const ArmConfig& cfg) {
  if (cfg.joint_count != kMaxJoints) return fail("joint count must be 6", "joints");
  for (int i = 0; i < cfg.joint_count; ++i) {
    const JointConfig& j = cfg.joints[i];
    // Each value by name, so the refusal says which one is not a number.
    const struct {
      const char* name;
      float v;
    } all[] = {{"dh.a", j.dh.a},
               {"dh.alpha", j.dh.alpha},
               {"dh.d", j.dh.d},
               {"dh.theta_offset", j.dh.theta_offset},
               {"q_min", j.q_min},
               {"q_max", j.q_max},
               {"v_max", j.v_max},
               {"a_max", j.a_max},
               {"j_max", j.j_max},
               {"direction", j.direction},
               {"home", j.home},
               {"servo_zero", j.servo_zero},
               {"servo_center_us", j.servo_center_us},
               {"servo_us_per_rad", j.servo_us_per_rad},
               {"servo_min_us", j.servo_min_us},
               {"servo_max_us", j.servo_max_us}};
    for (const auto& f : all)
      if (!finite(f.v)) return fail("not a finite number", f.name, i);
    if (!(j.q_min < j.q_max)) return fail("q_min must be below q_max", "q_min", i);
    if (j.q_max - j.q_min > 4.0f * 3.14159265f) return fail("range wider than 4*pi", "q_max", i);
    if (j.home < j.q_min || j.home > j.q_max) return fail("home outside the limits", "home", i);
    if (!(j.v_max > 0)) return fail("must be > 0", "v_max", i);
    if (!(j.a_max > 0)) return fail("must be > 0", "a_max", i);
    if (!(j.j_max > 0)) return fail("must be > 0", "j_max", i);
    if (j.direction != 1.0f && j.direction != -1.0f)
      return fail("must be +1 or -1", "direction", i);
    if (!(j.servo_us_per_rad > 0)) return fail("must be > 0", "servo_us_per_rad", i);
    if (!(j.servo_min_us >= kMinPulseUs && j.servo_min_us < j.servo_max_us &&
          j.servo_max_us <= kMaxPulseUs))
      return fail("need 200 <= min < max <= 3000 us", "servo_min_us", i);
    if (!(j.servo_center_us >= j.servo_min_us && j.servo_center_us <= j.servo_max_us))
      return fail("outside [servo_min_us, servo_max_us]", "servo_center_us", i);
    if (std::fabs(j.servo_zero) > 4.0f * 3.14159265f)
      return fail("must be within +-4*pi rad", "servo_zero", i);
  }
  for (int k = 0; k < 3; ++k) {
    if (!finite(cfg.base.p[k]) || std::fabs(cfg.base.p[k]) > kMaxFrameOffsetM)
      return fail("not finite or beyond 10 m", "base.position");
    if (!finite(cfg.tool.p[k]) || std::fabs(cfg.tool.p[k]) > kMaxFrameOffsetM)
      return fail("not finite or beyond 10 m", "tool.position");
  }
  if (!unit_quat(cfg.base.q)) return fail("quaternion not unit length", "base.orientation");
  if (!unit_quat(cfg.tool.q)) return fail("quaternion not unit length", "tool.orientation");
  if (!(cfg.gripper_open_us >= kMinPulseUs && cfg.gripper_open_us <= kMaxPulseUs))
    return fail("must be 200..3000 us", "gripper_open_us");
  if (!(cfg.gripper_closed_us >= kMinPulseUs && cfg.gripper_closed_us <= kMaxPulseUs))
    return fail("must be 200..3000 us", "gripper_closed_us");
  if (cfg.servo_rate_hz < 50 || cfg.servo_rate_hz > 333)
    return fail("must be 50..333 Hz", "servo_rate_hz");
  if (cfg.heartbeat_timeout_ms < kMinHeartbeatTimeoutMs ||
      cfg.heartbeat_timeout_ms > kMaxHeartbeatTimeoutMs)
    return fail("must be 50..10000 ms", "heartbeat_timeout_ms");
  if (cfg.telemetry_period_ms > 10000) return fail("must be <= 10000 ms", "telemetry_period_ms");
  if (!(cfg.gripper_time_s >= 0 && cfg.gripper_time_s <= 10))
    return fail("must be 0..10 s", "gripper_time_s");
  return {};
}

ArmConfig default_arm_config() {
  // The StereoGrasp desktop arm; firmware/arms/desktop6.yaml holds the same numbers (a test
  // checks they agree). Six 270-degree hobby servos (500-2500 us over 3*pi/2 rad), spherical
  // wrist: 0.10 m base column, 0.15 m upper arm, 0.02 m elbow offset, 0.15 m forearm to the
  // wrist centre, 0.05 m wrist to flange, TCP 0.06 m beyond the flange. Reach ~0.35 m.
  ArmConfig c;
  std::snprintf(c.arm_model, sizeof c.arm_model, "%s", "sg-desktop6");
  constexpr float kPi = 3.14159265358979f;
  const DhRow dh[kMaxJoints] = {{0.0f, kPi / 2, 0.10f, 0.0f}, {0.15f, 0.0f, 0.0f, kPi / 2},
                                {0.02f, kPi / 2, 0.0f, 0.0f}, {0.0f, -kPi / 2, 0.15f, 0.0f},
                                {0.0f, kPi / 2, 0.0f, 0.0f},  {0.0f, 0.0f, 0.05f, 0.0f}};
  for (int i = 0; i < kMaxJoints; ++i) {
    JointConfig& j = c.joints[i];
    j.dh = dh[i];
    j.q_min = -2.3f;
    j.q_max = 2.3f;
    const bool wrist = i >= 3;
    j.v_max = wrist ? 3.0f : 2.0f;
    j.a_max = wrist ? 12.0f : 8.0f;
    j.j_max = wrist ? 120.0f : 80.0f;
    j.direction = i == 2 ? -1.0f : 1.0f;
    j.servo_us_per_rad = 424.413f;
  }
  c.tool.p[2] = 0.06f;
  return c;
}

}  // namespace armfw
