// The arm: state machine, command execution, supervisor and motion, one 1 ms tick at a time.
//
// States (armlink.ArmState):
//   DISCONNECTED --Hello--> IDLE --move--> MOVING --done--> IDLE
//   MOVING --Stop--> STOPPING --at rest--> STOPPED --move--> MOVING
//   any --host silent > heartbeat_timeout--> STOPPING (fault HOST_TIMEOUT) --> STOPPED
//   any --EStop--> ESTOP (outputs held where they are)  --Reset--> IDLE
//   FAULT (limit violation) --Reset--> IDLE
// Motion commands are refused (Nack with a reason) in DISCONNECTED, FAULT and ESTOP. A new
// joint move while MOVING retargets from the current state (position, velocity, acceleration).
// MoveToPose runs the grasp sequence (core/motion/grasp_sequence.hpp); every IK and both
// straight lines are checked before the arm moves, so a refusal leaves it where it is. The
// check is spread over the control ticks (kCheckSolvesPerTick IK solutions of the line walks
// per tick) while the arm holds still; the command's reply is deferred until it is over: Ack
// and motion from the tick that ends it, or the refusal. Any other accepted command (all but GetStatus and
// GetConfig), a stop and the watchdog end a check under way: its reply is then
// NACK_CANCELLED. See docs/protocol.md §5.
// Every numeric field of a command is range-checked before anything else happens; a refused
// command changes nothing. An accepted command ends the one before it: a stop, an e-stop, a
// fault, a watchdog stop, a new joint move, Home or Grip ends a running grasp sequence for good.
// SetConfig never moves an output: refused while moving and when the commanded position lies
// outside the new limits.
#pragma once

#include <cstdint>

#include "armlink.pb.h"
#include "core/arm_config.hpp"
#include "core/hal.hpp"
#include "core/kinematics/arm_model.hpp"
#include "core/motion/grasp_sequence.hpp"
#include "core/motion/joint_trajectory.hpp"

namespace armfw {

class Arm {
 public:
  Arm();

  void configure(const ArmConfig& cfg);
  const ArmConfig& config() const { return cfg_; }

  // A Hello (new_session: a new session_id): leaves DISCONNECTED, clears a host-timeout stop.
  // A new session applies the host's watchdog request (0 = the configured heartbeat_timeout_ms,
  // else clamped to [kMinHeartbeatTimeoutMs, kMaxHeartbeatTimeoutMs]); a repeated Hello keeps
  // the session's. Returns the watchdog now in force, ms.
  uint32_t on_connect(bool new_session, uint32_t heartbeat_timeout_ms);
  // The host watchdog in force: this session's request, else the configuration's.
  uint32_t heartbeat_timeout_ms_applied() const {
    return session_timeout_ms_ != 0 ? session_timeout_ms_ : cfg_.heartbeat_timeout_ms;
  }
  // The receiver lost bytes (UART overrun, full ring): counted, and FAULT_RX_OVERFLOW reported
  // unless a more serious fault is pending. Cleared like HOST_TIMEOUT.
  void note_rx_overflow(uint32_t bytes_lost);
  uint32_t rx_overruns() const { return rx_overruns_; }
  // Any valid frame from the host keeps the watchdog fed.
  void feed_watchdog(uint32_t now_ms) { last_host_ms_ = now_ms; }

  // Executes a verified command; fills `reply` (Ack/Nack, or data for Get*). `seq` is echoed.
  // A MoveToPose that passes its field checks is not answered here: checking_seq() == seq
  // afterwards, and its reply comes from take_deferred_reply() once its check is over.
  void execute(uint32_t seq, const armlink_Command& cmd, uint32_t now_ms, armlink_Reply* reply);

  // The MoveToPose whose check is under way (its reply is still to come), 0 = none.
  uint32_t checking_seq() const { return check_seq_; }
  // The reply of a deferred command, once it is ready (check over, or cancelled): true and
  // seq/reply filled, once per reply. Ask after every execute() and every tick().
  bool take_deferred_reply(uint32_t* seq, armlink_Reply* reply);
  // A new session: a check under way is dropped without a reply (its seq was the old
  // session's; the new one numbers its commands from 1 again).
  void drop_check();

  // The work of a MoveToPose check per control tick, in one-branch IK solutions (a line-walk
  // point that tracks its branch is one, one that solves every branch three; see
  // CartesianLine::plan_steps): the 2 x 128 points take 68 ticks, the steps between checks
  // included (tools/mcu-cost measures the worst such tick, telemetry included).
  static constexpr int kCheckSolvesPerTick = 4;

  // One control period of dt seconds at time now_ms. Returns true when something happened
  // that the host should hear of at once (a state change: telemetry is sent immediately).
  bool tick(float dt, uint32_t now_ms);

  // Servo pulses for the current command (6 joints + gripper).
  void servo_pulses(float out[kServoChannels]) const;
  // Measured positions from the board's feedback, if it has any.
  void set_measured(const float q[kMaxJoints]);

  void telemetry(uint32_t now_ms, armlink_Telemetry* t) const;

  armlink_ArmState state() const { return state_; }
  armlink_MotionPhase phase() const { return phase_; }
  armlink_FaultCode fault() const { return fault_; }
  const float* q_cmd() const { return q_; }
  const float* qd_cmd() const { return v_; }
  bool gripper_closed() const { return gripper_closed_; }
  uint32_t last_seq() const { return last_seq_; }
  void set_fault_from_boot(uint32_t code) { boot_fault_ = code; }
  uint32_t boot_fault() const { return boot_fault_; }

 private:
  void nack(armlink_Reply* r, uint32_t seq, armlink_NackReason why, const char* detail) const;
  void start_grasp(uint32_t seq, const armlink_MoveToPose& m, armlink_Reply* reply);
  bool start_joint_move(const float* target, float speed_scale, armlink_MotionPhase phase,
                        uint32_t seq, armlink_Reply* reply);
  void begin_stop();
  void end_grasp();
  // Ends a check under way with NACK_CANCELLED (by_seq: the command that ended it; 0: the
  // watchdog).
  void end_check(uint32_t by_seq);
  void defer_reply(uint32_t seq, armlink_NackReason why, const char* detail);
  void clear_transient_fault();
  bool check_speed_scale(float s, uint32_t seq, armlink_Reply* reply, float* out) const;

  // Bounds on MoveToPose fields (the grasp check rejects most of these anyway; the bounds keep
  // float arithmetic away from values that cannot be a real request).
  static constexpr float kMaxPositionM = 10.0f;
  static constexpr float kMaxOffsetM = 1.0f;  // approach / retreat
  // How far past a limit the commanded position may be before it is a fault: float rounding of
  // a trajectory that ends exactly on the limit.
  static constexpr float kLimitTolerance = 1e-4f;

  ArmConfig cfg_;
  armlink_ArmState state_ = armlink_ArmState_STATE_DISCONNECTED;
  armlink_MotionPhase phase_ = armlink_MotionPhase_PHASE_NONE;
  armlink_FaultCode fault_ = armlink_FaultCode_FAULT_NONE;
  uint32_t boot_fault_ = 0;
  uint32_t last_host_ms_ = 0;
  uint32_t last_seq_ = 0;
  uint32_t session_timeout_ms_ = 0;  // Hello.heartbeat_timeout_ms as applied (0 = configured)
  uint32_t rx_overruns_ = 0;

  float q_[kMaxJoints] = {};  // commanded position
  float v_[kMaxJoints] = {};  // commanded velocity
  float a_[kMaxJoints] = {};  // commanded acceleration
  float q_meas_[kMaxJoints] = {};
  bool have_measured_ = false;

  ArmModel<float> model_;
  GraspSequence<float> grasp_;
  bool grasp_active_ = false;
  bool grasp_grips_ = true;  // MoveToPose.grip: false = the GRIP phase leaves the gripper alone
  uint32_t check_seq_ = 0;   // the MoveToPose being checked (reply deferred), 0 = none
  bool check_grips_ = true;  // its grip field
  struct Deferred {          // a deferred reply, ready to be sent
    bool ready = false;
    uint32_t seq = 0;
    armlink_NackReason reason = armlink_NackReason_NACK_NONE;  // NONE = Ack
    char detail[48] = {};
  } deferred_;
  JointTrajectory<float> traj_;
  JointTrajectory<float> plan_;  // a new move is planned here first: a refusal keeps traj_
  float traj_t_ = 0;
  bool gripper_closed_ = false;
  float gripper_timer_ = 0;
};

}  // namespace armfw
