#include "core/arm.hpp"

#include <cmath>
#include <cstdio>

#include "core/config_wire.hpp"
#include "core/kinematics/classify.hpp"
#include "core/servo_map.hpp"

namespace armfw {
namespace {

float clampf(float v, float lo, float hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

// The Nack detail of a grasp refusal (its value is the NackReason).
const char* refusal_text(GraspRefusal r) {
  switch (r) {
    case GraspRefusal::kMalformed:
      return "malformed";
    case GraspRefusal::kOutOfLimits:
      return "outside the joint limits";
    case GraspRefusal::kUnreachable:
      return "out of reach";
    case GraspRefusal::kOrientation:
      return "orientation unreachable";
    case GraspRefusal::kAllBranchesLimited:
      return "every IK branch outside the limits";
    case GraspRefusal::kSingularPath:
      return "line passes a singularity or flips branch";  // <= 47 characters
    case GraspRefusal::kNone:
    case GraspRefusal::kChecking:
      break;
  }
  return "refused";
}

}  // namespace

Arm::Arm() {
  configure(default_arm_config());
}

void Arm::configure(const ArmConfig& cfg) {
  cfg_ = cfg;
  model_.load(cfg_);
  end_grasp();
  // At power-up the servos are driven to home. Later (SetConfig) the commanded position is kept
  // as it is: the caller has checked that it lies inside the new limits, so no output moves.
  const bool power_up =
      state_ == armlink_ArmState_STATE_DISCONNECTED && phase_ == armlink_MotionPhase_PHASE_NONE;
  for (int i = 0; i < cfg_.joint_count; ++i) {
    if (power_up) q_[i] = cfg_.joints[i].home;
    v_[i] = a_[i] = 0;
  }
}

uint32_t Arm::on_connect(bool new_session, uint32_t heartbeat_timeout_ms) {
  if (state_ == armlink_ArmState_STATE_DISCONNECTED ||
      (state_ == armlink_ArmState_STATE_STOPPED &&
       fault_ == armlink_FaultCode_FAULT_HOST_TIMEOUT)) {
    state_ = armlink_ArmState_STATE_IDLE;
  }
  clear_transient_fault();
  // The host's watchdog request holds for its session; 0 keeps the configured one. Out-of-range
  // requests are clamped, not refused: a host asking for 10 ms still gets a watchdog (50 ms),
  // and the HelloReply tells it which one.
  if (new_session) {
    uint32_t t = heartbeat_timeout_ms;
    if (t != 0 && t < kMinHeartbeatTimeoutMs) t = kMinHeartbeatTimeoutMs;
    if (t > kMaxHeartbeatTimeoutMs) t = kMaxHeartbeatTimeoutMs;
    session_timeout_ms_ = t;
  }
  return heartbeat_timeout_ms_applied();
}

void Arm::clear_transient_fault() {
  if (fault_ == armlink_FaultCode_FAULT_HOST_TIMEOUT ||
      fault_ == armlink_FaultCode_FAULT_RX_OVERFLOW)
    fault_ = armlink_FaultCode_FAULT_NONE;
}

void Arm::note_rx_overflow(uint32_t bytes_lost) {
  rx_overruns_ += bytes_lost;
  // Lost bytes cost a frame (the host resends it), not the arm's safety: reported, the arm keeps
  // going. A fault that stops the arm is more important and is not overwritten.
  if (fault_ == armlink_FaultCode_FAULT_NONE) fault_ = armlink_FaultCode_FAULT_RX_OVERFLOW;
}

void Arm::nack(armlink_Reply* r, uint32_t seq, armlink_NackReason why, const char* detail) const {
  r->which_body = armlink_Reply_nack_tag;
  r->body.nack.seq = seq;
  r->body.nack.reason = why;
  std::snprintf(r->body.nack.detail, sizeof r->body.nack.detail, "%s", detail);
}

static void ack(armlink_Reply* r, uint32_t seq) {
  r->which_body = armlink_Reply_ack_tag;
  r->body.ack.seq = seq;
}

// speed_scale on the wire: 0 means "not set" (= 1), otherwise it must lie in (0, 1]. Anything
// else (negative, NaN, infinite, above 1) is refused, never replaced by full speed.
bool Arm::check_speed_scale(float s, uint32_t seq, armlink_Reply* reply, float* out) const {
  if (s == 0.0f) {
    *out = 1.0f;
    return true;
  }
  if (std::isfinite(s) && s > 0.0f && s <= 1.0f) {
    *out = s;
    return true;
  }
  char d[48];
  std::snprintf(d, sizeof d, "speed_scale=%.3f outside (0, 1]", double(s));
  nack(reply, seq, armlink_NackReason_NACK_MALFORMED, d);
  return false;
}

void Arm::start_grasp(uint32_t seq, const armlink_MoveToPose& m, armlink_Reply* reply) {
  if (!m.has_target || !m.target.has_position || !m.target.has_orientation) {
    nack(reply, seq, armlink_NackReason_NACK_MALFORMED, "target pose missing");
    return;
  }
  if (m.has_place && (!m.place.has_position || !m.place.has_orientation)) {
    nack(reply, seq, armlink_NackReason_NACK_MALFORMED, "place pose incomplete");
    return;
  }
  // Every numeric field, in wire order, before any planning: the detail names the first bad one.
  auto position_ok = [](const armlink_Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) &&
           std::fabs(v.x) <= kMaxPositionM && std::fabs(v.y) <= kMaxPositionM &&
           std::fabs(v.z) <= kMaxPositionM;
  };
  auto unit = [](const armlink_Quat& q) {
    const float n2 = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
    return std::isfinite(n2) && std::fabs(n2 - 1.0f) <= 1e-3f;
  };
  char d[48];
  if (!position_ok(m.target.position)) {
    nack(reply, seq, armlink_NackReason_NACK_MALFORMED, "target.position not finite or > 10 m");
    return;
  }
  if (!unit(m.target.orientation)) {
    nack(reply, seq, armlink_NackReason_NACK_BAD_QUATERNION, "target.orientation not unit");
    return;
  }
  if (!(m.approach >= 0.0f && m.approach <= kMaxOffsetM)) {  // false for NaN too
    std::snprintf(d, sizeof d, "approach=%.3f outside [0, %.1f] m", double(m.approach),
                  double(kMaxOffsetM));
    nack(reply, seq, armlink_NackReason_NACK_MALFORMED, d);
    return;
  }
  if (!(m.retreat >= 0.0f && m.retreat <= kMaxOffsetM)) {
    std::snprintf(d, sizeof d, "retreat=%.3f outside [0, %.1f] m", double(m.retreat),
                  double(kMaxOffsetM));
    nack(reply, seq, armlink_NackReason_NACK_MALFORMED, d);
    return;
  }
  if (m.has_place && !position_ok(m.place.position)) {
    nack(reply, seq, armlink_NackReason_NACK_MALFORMED, "place.position not finite or > 10 m");
    return;
  }
  if (m.has_place && !unit(m.place.orientation)) {
    nack(reply, seq, armlink_NackReason_NACK_BAD_QUATERNION, "place.orientation not unit");
    return;
  }
  GraspRequest<float> req;
  if (!check_speed_scale(m.speed_scale, seq, reply, &req.speed_scale)) return;
  auto to_pose = [](const armlink_Pose& w, Pose<float>* out) {
    out->R =
        to_matrix(Quat<float>{w.orientation.w, w.orientation.x, w.orientation.y, w.orientation.z});
    out->p = {w.position.x, w.position.y, w.position.z};
  };
  to_pose(m.target, &req.target);
  if (m.has_place) to_pose(m.place, &req.place);
  req.approach = m.approach;
  req.retreat = m.retreat;
  req.has_place = m.has_place;
  // A new grasp starts from rest: blend only joint moves (a line needs a standing start).
  if (state_ == armlink_ArmState_STATE_MOVING || state_ == armlink_ArmState_STATE_STOPPING) {
    nack(reply, seq, armlink_NackReason_NACK_BUSY, "arm is moving: stop it first");
    return;
  }
  // Accepted for checking: a check still under way is superseded by this one.
  end_check(seq);
  // The pre-grasp IK and the joint move to it now; the two line walks (256 IK solutions, far
  // more than a control tick) in slices from tick(), while the arm holds still.
  const GraspRefusal r = grasp_.begin(model_, cfg_, q_, req);
  if (r == GraspRefusal::kChecking) {
    check_seq_ = seq;  // no reply now: take_deferred_reply() has it when the check is over
    check_grips_ = m.grip;
    return;
  }
  nack(reply, seq, armlink_NackReason(int(r)), refusal_text(r));
}

void Arm::defer_reply(uint32_t seq, armlink_NackReason why, const char* detail) {
  deferred_.ready = true;
  deferred_.seq = seq;
  deferred_.reason = why;
  std::snprintf(deferred_.detail, sizeof deferred_.detail, "%s", detail);
}

void Arm::end_check(uint32_t by_seq) {
  if (check_seq_ == 0) return;
  grasp_.cancel();
  char d[48];
  if (by_seq != 0)
    std::snprintf(d, sizeof d, "check cancelled by seq %lu", static_cast<unsigned long>(by_seq));
  else
    std::snprintf(d, sizeof d, "check cancelled: host watchdog");
  defer_reply(check_seq_, armlink_NackReason_NACK_CANCELLED, d);
  check_seq_ = 0;
}

void Arm::drop_check() {
  if (check_seq_ == 0) return;
  grasp_.cancel();
  check_seq_ = 0;
  deferred_.ready = false;
}

bool Arm::take_deferred_reply(uint32_t* seq, armlink_Reply* reply) {
  if (!deferred_.ready) return false;
  deferred_.ready = false;
  *reply = armlink_Reply_init_zero;
  *seq = deferred_.seq;
  if (deferred_.reason == armlink_NackReason_NACK_NONE)
    ack(reply, deferred_.seq);
  else
    nack(reply, deferred_.seq, deferred_.reason, deferred_.detail);
  return true;
}

bool Arm::start_joint_move(const float* target, float speed_scale, armlink_MotionPhase phase,
                           uint32_t seq, armlink_Reply* reply) {
  const int n = cfg_.joint_count;
  char detail[48];
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(target[i])) {
      std::snprintf(detail, sizeof detail, "q%d not finite", i + 1);
      nack(reply, seq, armlink_NackReason_NACK_MALFORMED, detail);
      return false;
    }
  }
  for (int i = 0; i < n; ++i) {
    const JointConfig& j = cfg_.joints[i];
    if (target[i] < j.q_min || target[i] > j.q_max) {
      std::snprintf(detail, sizeof detail, "q%d=%.3f outside [%.3f, %.3f] rad", i + 1,
                    double(target[i]), double(j.q_min), double(j.q_max));
      nack(reply, seq, armlink_NackReason_NACK_OUT_OF_LIMITS, detail);
      return false;
    }
  }
  float scale = 1.0f;
  if (!check_speed_scale(speed_scale, seq, reply, &scale)) return false;
  JointLimits<float> lim[kMaxJoints];
  for (int i = 0; i < n; ++i)
    lim[i] = {cfg_.joints[i].v_max, cfg_.joints[i].a_max, cfg_.joints[i].j_max};
  // Planned into a scratch trajectory: a refusal leaves the running motion untouched.
  if (!plan_.plan(n, q_, v_, a_, target, lim, scale)) {
    nack(reply, seq, armlink_NackReason_NACK_MALFORMED, "trajectory could not be planned");
    return false;
  }
  // Blended from a moving start, the path can pass the target (or swing back past the start)
  // before it settles: the whole path must stay inside the limits, or the arm would run into
  // the limit supervisor (a fault and an abrupt hold) on a command that was acked.
  for (int i = 0; i < n; ++i) {
    float lo, hi;
    plan_.extent(i, &lo, &hi);
    const JointConfig& j = cfg_.joints[i];
    if (lo < j.q_min - kLimitTolerance || hi > j.q_max + kLimitTolerance) {
      std::snprintf(detail, sizeof detail, "q%d would reach %.3f braking: limit %.3f", i + 1,
                    double(lo < j.q_min ? lo : hi), double(lo < j.q_min ? j.q_min : j.q_max));
      nack(reply, seq, armlink_NackReason_NACK_OUT_OF_LIMITS, detail);
      return false;
    }
  }
  traj_ = plan_;
  traj_t_ = 0;
  end_check(seq);
  end_grasp();  // a new motion command ends a running grasp sequence
  state_ = armlink_ArmState_STATE_MOVING;
  phase_ = phase;
  clear_transient_fault();
  ack(reply, seq);
  return true;
}

void Arm::end_grasp() {
  grasp_active_ = false;
}

void Arm::begin_stop() {
  // Whatever ran is over: a grasp does not resume after a stop, and no grasp phase is reported
  // while the arm decelerates.
  end_grasp();
  if (state_ == armlink_ArmState_STATE_MOVING || state_ == armlink_ArmState_STATE_STOPPING) {
    state_ = armlink_ArmState_STATE_STOPPING;
    phase_ = armlink_MotionPhase_PHASE_NONE;
  } else if (state_ == armlink_ArmState_STATE_IDLE) {
    state_ = armlink_ArmState_STATE_STOPPED;
    phase_ = armlink_MotionPhase_PHASE_NONE;
  }
}

void Arm::execute(uint32_t seq, const armlink_Command& cmd, uint32_t now_ms, armlink_Reply* reply) {
  (void)now_ms;
  *reply = armlink_Reply_init_zero;
  last_seq_ = seq;
  const bool blocked =
      state_ == armlink_ArmState_STATE_ESTOP || state_ == armlink_ArmState_STATE_FAULT;
  const bool motion = cmd.which_body == armlink_Command_move_joints_tag ||
                      cmd.which_body == armlink_Command_move_to_pose_tag ||
                      cmd.which_body == armlink_Command_home_tag ||
                      cmd.which_body == armlink_Command_grip_tag;
  if (motion && state_ == armlink_ArmState_STATE_DISCONNECTED) {
    nack(reply, seq, armlink_NackReason_NACK_NOT_CONNECTED, "send Hello first");
    return;
  }
  if (motion && blocked) {
    nack(reply, seq, armlink_NackReason_NACK_BAD_STATE,
         state_ == armlink_ArmState_STATE_ESTOP ? "in ESTOP: send Reset" : "in FAULT: send Reset");
    return;
  }
  switch (cmd.which_body) {
    case armlink_Command_move_joints_tag: {
      const armlink_MoveJoints& m = cmd.body.move_joints;
      if (m.q_count != cfg_.joint_count) {
        char d[48];
        std::snprintf(d, sizeof d, "need %d joint values, got %d", cfg_.joint_count,
                      int(m.q_count));
        nack(reply, seq, armlink_NackReason_NACK_MALFORMED, d);
        return;
      }
      start_joint_move(m.q, m.speed_scale, armlink_MotionPhase_PHASE_JOINT_MOVE, seq, reply);
      return;
    }
    case armlink_Command_home_tag: {
      float home[kMaxJoints];
      for (int i = 0; i < cfg_.joint_count; ++i) home[i] = cfg_.joints[i].home;
      start_joint_move(home, 0.0f, armlink_MotionPhase_PHASE_HOMING, seq, reply);
      return;
    }
    case armlink_Command_grip_tag:
      // The grasp sequence owns the gripper while it runs: a Grip ends it (controlled stop), so
      // the gripper does what this command says and the arm does not carry on with the grasp.
      end_check(seq);
      if (grasp_active_) begin_stop();
      gripper_closed_ = cmd.body.grip.close;
      gripper_timer_ = cfg_.gripper_time_s;
      ack(reply, seq);
      return;
    case armlink_Command_move_to_pose_tag:
      start_grasp(seq, cmd.body.move_to_pose, reply);
      return;
    case armlink_Command_stop_tag:
      end_check(seq);
      begin_stop();
      ack(reply, seq);
      return;
    case armlink_Command_estop_tag:
      // Immediate hold: the command freezes where it is, no deceleration.
      end_check(seq);
      end_grasp();
      for (int i = 0; i < kMaxJoints; ++i) v_[i] = a_[i] = 0;
      state_ = armlink_ArmState_STATE_ESTOP;
      phase_ = armlink_MotionPhase_PHASE_NONE;
      ack(reply, seq);
      return;
    case armlink_Command_reset_tag:
      end_check(seq);
      if (state_ == armlink_ArmState_STATE_ESTOP || state_ == armlink_ArmState_STATE_FAULT ||
          state_ == armlink_ArmState_STATE_STOPPED) {
        state_ = armlink_ArmState_STATE_IDLE;
        fault_ = armlink_FaultCode_FAULT_NONE;
      }
      clear_transient_fault();
      ack(reply, seq);
      return;
    case armlink_Command_set_config_tag: {
      if (state_ == armlink_ArmState_STATE_MOVING || state_ == armlink_ArmState_STATE_STOPPING) {
        nack(reply, seq, armlink_NackReason_NACK_BUSY, "stop the arm before reconfiguring");
        return;
      }
      ArmConfig c;
      const ConfigError e = config_from_wire(cmd.body.set_config.config, &c);
      if (!e.ok) {
        char d[48];
        std::snprintf(d, sizeof d, "%s: %s", e.field, e.reason);
        nack(reply, seq, armlink_NackReason_NACK_BAD_CONFIG, d);
        return;
      }
      char why[48];
      if (classify(c, why, sizeof why) != KinematicClass::kOrthoParallelSphericalWrist) {
        nack(reply, seq, armlink_NackReason_NACK_UNSUPPORTED_ARM, why);
        return;
      }
      // A configuration change never moves an output: the commanded position must already lie
      // inside the new limits (clamping it would make the servo jump in one tick).
      for (int i = 0; i < cfg_.joint_count; ++i) {
        if (q_[i] < c.joints[i].q_min || q_[i] > c.joints[i].q_max) {
          char d[48];
          std::snprintf(d, sizeof d, "q%d=%.3f outside new [%.3f, %.3f] rad", i + 1, double(q_[i]),
                        double(c.joints[i].q_min), double(c.joints[i].q_max));
          nack(reply, seq, armlink_NackReason_NACK_OUT_OF_LIMITS, d);
          return;
        }
      }
      end_check(seq);  // the check was against the old model and limits
      configure(c);
      ack(reply, seq);
      return;
    }
    case armlink_Command_get_config_tag:
      reply->which_body = armlink_Reply_config_tag;
      config_to_wire(cfg_, &reply->body.config);
      return;
    case armlink_Command_get_status_tag:
      reply->which_body = armlink_Reply_telemetry_tag;
      telemetry(now_ms, &reply->body.telemetry);
      return;
    default:
      nack(reply, seq, armlink_NackReason_NACK_MALFORMED, "empty command");
      return;
  }
}

bool Arm::tick(float dt, uint32_t now_ms) {
  const armlink_ArmState before = state_;
  const armlink_MotionPhase phase_before = phase_;
  const int n = cfg_.joint_count;

  const armlink_FaultCode fault_before = fault_;

  // Supervisor: the host watchdog. A silent host means nobody watches the arm: stop it. ESTOP and
  // FAULT already hold the outputs, and their fault code must not be overwritten.
  const uint32_t timeout = heartbeat_timeout_ms_applied();
  if (state_ != armlink_ArmState_STATE_DISCONNECTED && state_ != armlink_ArmState_STATE_ESTOP &&
      state_ != armlink_ArmState_STATE_FAULT && timeout > 0 &&
      uint32_t(now_ms - last_host_ms_) > timeout &&
      fault_ != armlink_FaultCode_FAULT_HOST_TIMEOUT) {
    fault_ = armlink_FaultCode_FAULT_HOST_TIMEOUT;
    end_check(0);
    begin_stop();
  }

  if (gripper_timer_ > 0) gripper_timer_ -= dt;

  switch (state_) {
    case armlink_ArmState_STATE_MOVING: {
      if (grasp_active_) {
        bool closed = gripper_closed_;
        const GraspPhase ph = grasp_.tick(dt, q_, v_, &closed);
        if (grasp_grips_) gripper_closed_ = closed;
        for (int i = 0; i < n; ++i) a_[i] = 0;
        if (ph == GraspPhase::kDone) {
          grasp_active_ = false;
          for (int i = 0; i < n; ++i) v_[i] = 0;
          state_ = armlink_ArmState_STATE_IDLE;
          phase_ = armlink_MotionPhase_PHASE_DONE;
        } else if (ph == GraspPhase::kNone) {
          // The line lost its IK branch mid-path: hold where the last good step left the arm.
          grasp_active_ = false;
          for (int i = 0; i < n; ++i) v_[i] = 0;
          state_ = armlink_ArmState_STATE_FAULT;
          fault_ = armlink_FaultCode_FAULT_IK_LOST;
          phase_ = armlink_MotionPhase_PHASE_NONE;
        } else {
          phase_ = armlink_MotionPhase(int(ph));
        }
        break;
      }
      traj_t_ += dt;
      traj_.sample(traj_t_, q_, v_, a_);
      if (traj_t_ >= traj_.duration()) {
        for (int i = 0; i < n; ++i) v_[i] = a_[i] = 0;
        state_ = armlink_ArmState_STATE_IDLE;
        phase_ = armlink_MotionPhase_PHASE_DONE;
      }
      break;
    }
    case armlink_ArmState_STATE_STOPPING: {
      // Controlled stop: each joint decelerates at its acceleration limit.
      bool rest = true;
      for (int i = 0; i < n; ++i) {
        const float dv = cfg_.joints[i].a_max * dt;
        const float v0 = v_[i];
        float v1 = std::fabs(v0) <= dv ? 0.0f : v0 - std::copysign(dv, v0);
        q_[i] += 0.5f * (v0 + v1) * dt;
        a_[i] = (v1 - v0) / dt;
        v_[i] = v1;
        if (v1 != 0.0f) rest = false;
      }
      if (rest) {
        for (int i = 0; i < n; ++i) a_[i] = 0;
        state_ = armlink_ArmState_STATE_STOPPED;
        phase_ = armlink_MotionPhase_PHASE_NONE;
      }
      break;
    }
    default:
      break;
  }

  // A MoveToPose check under way takes its next slice; the arm holds still until the verdict.
  // Every state change ends a check (end_check), so it only runs in IDLE or STOPPED.
  if (check_seq_ != 0) {
    const GraspRefusal r = grasp_.check(kCheckSolvesPerTick);
    if (r == GraspRefusal::kNone) {
      grasp_active_ = true;
      grasp_grips_ = check_grips_;
      state_ = armlink_ArmState_STATE_MOVING;
      phase_ = armlink_MotionPhase_PHASE_TO_PREGRASP;
      clear_transient_fault();
      defer_reply(check_seq_, armlink_NackReason_NACK_NONE, "");
      check_seq_ = 0;
    } else if (r != GraspRefusal::kChecking) {
      defer_reply(check_seq_, armlink_NackReason(int(r)), refusal_text(r));
      check_seq_ = 0;
    }
  }

  // Never command outside the limits: a violation is a fault, the output holds at the limit.
  for (int i = 0; i < n; ++i) {
    const JointConfig& j = cfg_.joints[i];
    if (q_[i] < j.q_min - kLimitTolerance || q_[i] > j.q_max + kLimitTolerance) {
      q_[i] = clampf(q_[i], j.q_min, j.q_max);
      v_[i] = a_[i] = 0;
      end_grasp();
      state_ = armlink_ArmState_STATE_FAULT;
      phase_ = armlink_MotionPhase_PHASE_NONE;
      fault_ = armlink_FaultCode_FAULT_LIMIT;
    }
  }
  return state_ != before || phase_ != phase_before || fault_ != fault_before;
}

void Arm::servo_pulses(float out[kServoChannels]) const {
  map_servos(cfg_, q_, gripper_closed_, out);
}

void Arm::set_measured(const float q[kMaxJoints]) {
  for (int i = 0; i < kMaxJoints; ++i) q_meas_[i] = q[i];
  have_measured_ = true;
}

void Arm::telemetry(uint32_t now_ms, armlink_Telemetry* t) const {
  *t = armlink_Telemetry_init_zero;
  const int n = cfg_.joint_count;
  t->uptime_ms = now_ms;
  t->state = state_;
  t->phase = phase_;
  t->q_count = t->qd_count = t->q_cmd_count = pb_size_t(n);
  for (int i = 0; i < n; ++i) {
    t->q[i] = have_measured_ ? q_meas_[i] : q_[i];
    t->qd[i] = v_[i];
    t->q_cmd[i] = q_[i];
  }
  t->gripper_closed = gripper_closed_;
  t->fault = fault_;
  // last_seq >= N tells a host that command N has taken effect: not yet for a MoveToPose under
  // check (nor for what came after it), whose effect is its verdict.
  t->last_seq = check_seq_ != 0 && last_seq_ >= check_seq_ ? check_seq_ - 1 : last_seq_;
  const Transform<float> tcp = fk_tcp(model_, q_);
  const Quat<float> tq = to_quat(tcp.R);
  t->has_tcp = true;
  t->tcp.has_position = true;
  t->tcp.position = {tcp.p.x, tcp.p.y, tcp.p.z};
  t->tcp.has_orientation = true;
  t->tcp.orientation = {tq.w, tq.x, tq.y, tq.z};
  t->rx_overruns = rx_overruns_;
  t->checking_seq = check_seq_;
  t->motion_remaining_s =
      state_ == armlink_ArmState_STATE_MOVING ? traj_.duration() - traj_t_ : 0.0f;
}

}  // namespace armfw
