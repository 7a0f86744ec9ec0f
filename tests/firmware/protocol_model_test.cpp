// Model-based test of the firmware core: a small reference model of the protocol's state
// machine, written from docs/protocol.md (§4 session, §5 commands, §6 states), runs side by side
// with the real core (Firmware, driven through its byte input as on the board) under a random
// command sequence: every command type with valid and invalid fields, duplicates, reordering,
// drops, corrupted frames, silences longer than the watchdog, reconnects, SetConfig mid-motion,
// receiver overruns.
//
// The model predicts every session verdict (execute / resend cached reply / ignore / pending),
// every refusal the rules determine, the watchdog to the millisecond, and the state, phase and
// fault after every command and tick. A MoveToPose is answered when its check, spread over the
// ticks, is over: the model expects no reply at once, nothing moving meanwhile, the reply
// within kCheckDeadlineMs, retransmissions of it unanswered until then, and NACK_CANCELLED for
// it, before their own reply, when an accepted command or the watchdog ends the check. What only the kinematics can know (whether a pose is reachable,
// when a trajectory arrives) it takes from the core and checks for being allowed: a refusal
// from the documented set, forward progress through the grasp phases, arrival exactly at the
// commanded target. Invariants, every tick: every output inside its joint limits; no output
// steps more than v_max * dt; after a stop, e-stop, fault or watchdog stop nothing moves (a
// stop only decelerates) until a new verified command; a new command ends the one before it;
// no command is executed twice (executed count and command digest in every telemetry equal the
// model's); the reported state equals the model's.
//
//   SG_MODEL_SEED=1234 SG_MODEL_STEPS=100000 test_firmware --gtest_filter='ProtocolModel.*'
#include <gtest/gtest.h>
#include <pb_encode.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "codec/crc32c.hpp"
#include "codec/frame.hpp"
#include "codec/packet.hpp"
#include "core/config_wire.hpp"
#include "core/firmware.hpp"

namespace {

using armfw::kMaxJoints;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// ---- the board the core runs on ----------------------------------------------------------

class ModelHal final : public armfw::Hal {
 public:
  size_t serial_write(const uint8_t* data, size_t n) override {
    for (size_t i = 0; i < n; ++i) {
      if (!deframer_.push(data[i])) continue;
      armlink_Packet p;
      if (armlink::packet_from_payload(deframer_.payload(), deframer_.size(), &p))
        inbox.push_back(p);
    }
    return n;
  }
  void set_servo_pulses(const float*) override {}
  uint32_t rx_overruns() override { return overruns; }
  bool persist_config(const uint8_t*, size_t) override { return persist_ok; }

  std::vector<armlink_Packet> inbox;
  uint32_t overruns = 0;
  bool persist_ok = true;

 private:
  armlink::Deframer deframer_;
};

// ---- the reference model -------------------------------------------------------------------

enum class Motion { kNone, kJoint, kHoming, kGrasp };

bool is_grasp_phase(armlink_MotionPhase p) {
  return p >= armlink_MotionPhase_PHASE_TO_PREGRASP && p <= armlink_MotionPhase_PHASE_RELEASE;
}

// What the model expects a command to get.
struct Expect {
  // kIkDependent: a MoveToPose, Ack or an IK refusal. kBlendDependent: a joint move from a
  // moving start, Ack or OUT_OF_LIMITS when braking from the current speed would pass a limit.
  enum Kind { kAck, kNack, kConfig, kTelemetry, kIkDependent, kBlendDependent } kind = kAck;
  armlink_NackReason reason = armlink_NackReason_NACK_NONE;
  const char* field = nullptr;  // the detail must name it
};

std::vector<uint8_t> encode_reply(const armlink_Reply& r) {
  std::vector<uint8_t> b(armlink_Reply_size + 8);
  pb_ostream_t os = pb_ostream_from_buffer(b.data(), b.size());
  pb_encode(&os, armlink_Reply_fields, &r);
  b.resize(os.bytes_written);
  return b;
}

struct Model {
  // session (§4)
  uint32_t session = 0;
  uint32_t last_exec = 0;
  struct Cached {
    uint32_t seq = 0;
    std::vector<uint8_t> reply;
    bool pending = false;  // a MoveToPose under check: no reply yet
  } cache[8];
  // The MoveToPose whose check runs (reply deferred), 0 = none; when it began; its grip field.
  uint32_t check_seq = 0;
  uint32_t check_since_ms = 0;
  bool check_grips = false;
  uint32_t session_timeout = 0;  // from Hello, 0 = configured
  uint32_t last_host_ms = 0;
  uint32_t executed = 0, digest = 0;
  // arm (§5, §6)
  armlink_ArmState state = armlink_ArmState_STATE_DISCONNECTED;
  armlink_MotionPhase phase = armlink_MotionPhase_PHASE_NONE;
  armlink_FaultCode fault = armlink_FaultCode_FAULT_NONE;
  Motion motion = Motion::kNone;
  float target[kMaxJoints] = {};
  bool grasp_grips = false;
  bool gripper = false;
  armfw::ArmConfig cfg = armfw::default_arm_config();
  uint32_t overruns = 0;

  bool connected() const { return session != 0; }
  uint32_t timeout() const { return session_timeout ? session_timeout : cfg.heartbeat_timeout_ms; }

  void clear_transient() {
    if (fault == armlink_FaultCode_FAULT_HOST_TIMEOUT ||
        fault == armlink_FaultCode_FAULT_RX_OVERFLOW)
      fault = armlink_FaultCode_FAULT_NONE;
  }
  void begin_stop() {
    if (motion == Motion::kGrasp) motion = Motion::kNone;
    if (state == armlink_ArmState_STATE_MOVING || state == armlink_ArmState_STATE_STOPPING) {
      state = armlink_ArmState_STATE_STOPPING;
      phase = armlink_MotionPhase_PHASE_NONE;
      motion = Motion::kNone;
    } else if (state == armlink_ArmState_STATE_IDLE) {
      state = armlink_ArmState_STATE_STOPPED;
      phase = armlink_MotionPhase_PHASE_NONE;
    }
  }
  void hello(uint32_t id, uint32_t req, bool* fresh) {
    *fresh = id != 0 && id != session;
    if (*fresh || id == 0) {
      session = id;
      last_exec = 0;
      for (auto& c : cache) c.seq = 0;
      executed = digest = 0;
      check_seq = 0;  // dropped without a reply: its seq belongs to the old session
    }
    if (state == armlink_ArmState_STATE_DISCONNECTED ||
        (state == armlink_ArmState_STATE_STOPPED && fault == armlink_FaultCode_FAULT_HOST_TIMEOUT))
      state = armlink_ArmState_STATE_IDLE;
    clear_transient();
    if (*fresh) {
      uint32_t t = req;
      if (t != 0 && t < armfw::kMinHeartbeatTimeoutMs) t = armfw::kMinHeartbeatTimeoutMs;
      if (t > armfw::kMaxHeartbeatTimeoutMs) t = armfw::kMaxHeartbeatTimeoutMs;
      session_timeout = t;
    }
  }
};

// ---- the test --------------------------------------------------------------------------------

class ModelRun {
 public:
  explicit ModelRun(uint32_t seed) : rng_(seed), fw_(std::make_unique<armfw::Firmware>(hal_)) {
    fw_->boot(nullptr, 0);
    snapshot();
  }

  // One random step; "" or what went wrong.
  std::string step() {
    // A MoveToPose under check: most of the time the host waits for its reply (so grasps run),
    // else it carries on and the next command ends the check.
    if (m_.check_seq != 0) {
      if (chance(60)) return run_ticks(int(kCheckDeadlineMs), true);
      if (chance(20)) return duplicate();  // a host whose answer is late resends it
    }
    const int r = int(rng_() % 1000);
    if (r < 520) return run_ticks(1 + int(rng_() % 20), true);
    if (r < 545) return silence();
    if (r < 800) return command(next_seq_);
    if (r < 830) return duplicate();
    if (r < 850) return reorder();
    if (r < 870) return corrupted();
    if (r < 885) return hello(fresh_id(), random_timeout_request());
    if (r < 893) return hello(m_.session ? m_.session : fresh_id(), random_timeout_request());
    if (r < 898) return wrong_version_hello();
    if (r < 908) {
      hal_.overruns += 1 + uint32_t(rng_() % 40);
      return "";
    }
    return command(next_seq_);
  }

  uint64_t ticks() const { return ticks_; }
  uint64_t executed_total() const { return executed_total_; }
  uint64_t grasps_accepted() const { return grasps_; }
  uint64_t moves_done() const { return moves_done_; }
  uint64_t watchdog_stops() const { return watchdogs_; }
  uint64_t checks_done() const { return checks_done_; }
  uint64_t checks_cancelled() const { return checks_cancelled_; }
  uint64_t pending_duplicates() const { return pending_dups_; }
  uint64_t limit_faults() const { return limit_faults_; }
  uint64_t blend_refusals() const { return blend_refusals_; }

 private:
  const armfw::Arm& arm() const { return fw_->arm(); }

  float uni(float a, float b) { return std::uniform_real_distribution<float>(a, b)(rng_); }
  bool chance(int percent) { return int(rng_() % 100) < percent; }
  uint32_t fresh_id() { return 1 + uint32_t(rng_() % 0x7fffffff); }
  uint32_t random_timeout_request() {
    switch (rng_() % 6) {
      case 0:
      case 1:
        return 0;
      case 2:
        return uint32_t(rng_() % 60);  // below the floor: clamped to 50
      case 3:
        return 20000 + uint32_t(rng_() % 100000);  // above the ceiling: clamped to 10000
      default:
        return 50 + uint32_t(rng_() % 700);
    }
  }

  void send_frame(const uint8_t* f, size_t n) { fw_->on_rx(f, n); }
  void send(const armlink_Packet& p, bool feeds) {
    uint8_t frame[armlink::kMaxFrame];
    const size_t n = armlink::packet_to_frame(p, frame, sizeof frame);
    send_frame(frame, n);
    if (feeds) m_.last_host_ms = fw_->uptime_ms();
  }

  // ---- time ----
  std::string run_ticks(int n, bool host_alive) {
    for (int i = 0; i < n; ++i) {
      if (host_alive && fw_->uptime_ms() - last_heartbeat_ms_ >= 100) {
        last_heartbeat_ms_ = fw_->uptime_ms();
        armlink_Packet p = armlink_Packet_init_zero;
        p.which_body = armlink_Packet_heartbeat_tag;
        send(p, m_.connected());
        hal_.inbox.clear();
      }
      const std::string e = tick();
      if (!e.empty()) return e;
    }
    return "";
  }

  std::string silence() {
    // Longer than the watchdog in force: it must stop the arm, to the millisecond.
    return run_ticks(int(m_.timeout()) + 1 + int(rng_() % 300), false);
  }

  std::string tick() {
    // The model's prediction for this tick, made before the core runs it (Firmware::tick:
    // overruns, then the watchdog, then motion).
    const uint32_t now = fw_->uptime_ms() + 1;
    if (hal_.overruns != m_.overruns) {
      m_.overruns = hal_.overruns;
      if (m_.fault == armlink_FaultCode_FAULT_NONE) m_.fault = armlink_FaultCode_FAULT_RX_OVERFLOW;
    }
    bool watchdog = false;
    if (m_.state != armlink_ArmState_STATE_DISCONNECTED &&
        m_.state != armlink_ArmState_STATE_ESTOP && m_.state != armlink_ArmState_STATE_FAULT &&
        m_.timeout() > 0 && now - m_.last_host_ms > m_.timeout() &&
        m_.fault != armlink_FaultCode_FAULT_HOST_TIMEOUT) {
      m_.fault = armlink_FaultCode_FAULT_HOST_TIMEOUT;
      m_.begin_stop();
      watchdog = true;
      ++watchdogs_;
    }
    const uint32_t check_cancelled = watchdog ? m_.check_seq : 0;
    const bool gripper_before = arm().gripper_closed();
    const armlink_ArmState s0 = arm().state();  // after the commands since the last tick
    fw_->tick();
    ++ticks_;
    if (watchdog && arm().fault() != armlink_FaultCode_FAULT_HOST_TIMEOUT)
      return "watchdog did not trip at " + std::to_string(now) + " ms (timeout " +
             std::to_string(m_.timeout()) + ")";

    // What only the motion can tell: arrival, grasp progress, a stop reaching rest, a fault.
    const armlink_ArmState s = arm().state();
    const armlink_MotionPhase ph = arm().phase();
    if (m_.state == armlink_ArmState_STATE_MOVING) {
      if (s == armlink_ArmState_STATE_IDLE && ph == armlink_MotionPhase_PHASE_DONE) {
        if (m_.motion == Motion::kJoint || m_.motion == Motion::kHoming)
          for (int i = 0; i < kMaxJoints; ++i)
            if (std::fabs(arm().q_cmd()[i] - m_.target[i]) > 1e-4f)
              return "joint move done away from its target: q" + std::to_string(i + 1) + "=" +
                     std::to_string(arm().q_cmd()[i]) + " target " + std::to_string(m_.target[i]);
        m_.state = s;
        m_.phase = ph;
        m_.motion = Motion::kNone;
        ++moves_done_;
      } else if (s == armlink_ArmState_STATE_FAULT) {
        // Every path was checked inside the limits before it was acked: a limit fault while
        // moving means a command was executed that was not fully verified.
        if (arm().fault() == armlink_FaultCode_FAULT_LIMIT)
          return "a verified move ran into a joint limit (FAULT_LIMIT while MOVING)";
        if (!(arm().fault() == armlink_FaultCode_FAULT_IK_LOST && m_.motion == Motion::kGrasp))
          return "unexpected fault " + std::to_string(arm().fault()) + " while moving";
        m_.state = s;
        m_.phase = armlink_MotionPhase_PHASE_NONE;
        m_.fault = arm().fault();
        m_.motion = Motion::kNone;
        ++limit_faults_;
      } else if (m_.motion == Motion::kGrasp && s == armlink_ArmState_STATE_MOVING) {
        if (ph < m_.phase || !is_grasp_phase(ph))
          return "grasp phase went from " + std::to_string(m_.phase) + " to " + std::to_string(ph);
        m_.phase = ph;
      }
    } else if (m_.state == armlink_ArmState_STATE_STOPPING) {
      if (s == armlink_ArmState_STATE_STOPPED) {
        for (int i = 0; i < kMaxJoints; ++i)
          if (arm().qd_cmd()[i] != 0.0f) return "STOPPED with a joint still moving";
        m_.state = s;
      } else if (s == armlink_ArmState_STATE_FAULT &&
                 arm().fault() == armlink_FaultCode_FAULT_LIMIT) {
        m_.state = s;
        m_.fault = arm().fault();
        ++limit_faults_;
      }
    }
    // The reply of a MoveToPose under check: NACK_CANCELLED if the watchdog ended it, else the
    // verdict once the check is over (and not later than kCheckDeadlineMs).
    if (m_.check_seq != 0) {
      const uint32_t cs = m_.check_seq;
      const armlink_Reply* r = nullptr;
      for (const armlink_Packet& q : hal_.inbox)
        if (q.which_body == armlink_Packet_reply_tag && q.ack == cs) r = &q.body.reply;
      if (check_cancelled == cs) {
        std::string err = expect_cancelled(r, cs, "watchdog");
        if (!err.empty()) return err;
      } else if (r) {
        m_.check_seq = 0;
        std::string err = check_reply(*r, {Expect::kIkDependent}, check_gen_, true);
        if (!err.empty()) return "MoveToPose " + std::to_string(cs) + ": " + err;
        m_.cache[cs % 8] = {cs, encode_reply(*r), false};
        ++checks_done_;
      } else if (now - m_.check_since_ms > kCheckDeadlineMs) {
        return "MoveToPose " + std::to_string(cs) + " still unanswered after " +
               std::to_string(now - m_.check_since_ms) + " ms of checking";
      }
    }
    std::string e = compare("after tick");
    if (!e.empty()) return e;

    // Invariants on the outputs.
    const armfw::ArmConfig& cfg = m_.cfg;
    const float dt = 1e-3f;
    for (int i = 0; i < kMaxJoints; ++i) {
      const float q = arm().q_cmd()[i], q0 = prev_q_[i];
      const armfw::JointConfig& j = cfg.joints[i];
      if (!(q >= j.q_min - 1e-4f && q <= j.q_max + 1e-4f))
        return "q" + std::to_string(i + 1) + "=" + std::to_string(q) + " outside its limits";
      if (std::fabs(q - q0) > j.v_max * dt * 1.001f + 2e-6f)
        return "q" + std::to_string(i + 1) + " stepped " + std::to_string(q - q0) +
               " rad in one tick (v_max " + std::to_string(j.v_max) + ", state " +
               std::to_string(s) + ", phase " + std::to_string(ph) + ", qd " +
               std::to_string(arm().qd_cmd()[i]) + " was " + std::to_string(prev_qd_[i]) + ")";
      // Held: at rest now and at the previous tick (the tick that arrives or faults may move).
      const bool held =
          s != armlink_ArmState_STATE_MOVING && s != armlink_ArmState_STATE_STOPPING &&
          s0 != armlink_ArmState_STATE_MOVING && s0 != armlink_ArmState_STATE_STOPPING;
      if (held && q != q0)
        return "q" + std::to_string(i + 1) + " moved in state " + std::to_string(s);
      if (s == armlink_ArmState_STATE_STOPPING && s0 == armlink_ArmState_STATE_STOPPING &&
          std::fabs(arm().qd_cmd()[i]) > std::fabs(prev_qd_[i]) + 1e-6f)
        return "q" + std::to_string(i + 1) + " sped up while stopping";
    }
    if (arm().gripper_closed() != gripper_before &&
        !(m_.motion == Motion::kGrasp && m_.grasp_grips))
      return "the gripper moved with no command and no grasp";
    m_.gripper = arm().gripper_closed();
    e = check_inbox_telemetry();
    if (!e.empty()) return e;
    snapshot();
    return "";
  }

  void snapshot() {
    for (int i = 0; i < kMaxJoints; ++i) {
      prev_q_[i] = arm().q_cmd()[i];
      prev_qd_[i] = arm().qd_cmd()[i];
    }
  }

  std::string compare(const char* when) const {
    if (arm().state() != m_.state)
      return std::string(when) + ": state " + std::to_string(arm().state()) + ", model " +
             std::to_string(m_.state);
    if (arm().fault() != m_.fault)
      return std::string(when) + ": fault " + std::to_string(arm().fault()) + ", model " +
             std::to_string(m_.fault);
    if (arm().phase() != m_.phase)
      return std::string(when) + ": phase " + std::to_string(arm().phase()) + ", model " +
             std::to_string(m_.phase);
    if (is_grasp_phase(arm().phase()) && m_.motion != Motion::kGrasp)
      return std::string(when) + ": a grasp phase with no grasp running";
    if (arm().gripper_closed() != m_.gripper && m_.motion != Motion::kGrasp)
      return std::string(when) + ": gripper differs from the model";
    return "";
  }

  // Unsolicited telemetry says what the model says; exactly-once via executed and digest.
  std::string check_inbox_telemetry() {
    for (const armlink_Packet& p : hal_.inbox) {
      if (p.which_body != armlink_Packet_reply_tag || p.ack != 0 ||
          p.body.reply.which_body != armlink_Reply_telemetry_tag)
        continue;
      const armlink_Telemetry& t = p.body.reply.body.telemetry;
      if (t.state != m_.state || t.fault != m_.fault || t.phase != m_.phase)
        return "telemetry reports state/phase/fault " + std::to_string(t.state) + "/" +
               std::to_string(t.phase) + "/" + std::to_string(t.fault) + ", model " +
               std::to_string(m_.state) + "/" + std::to_string(m_.phase) + "/" +
               std::to_string(m_.fault);
      if (t.executed != m_.executed || t.command_digest != m_.digest)
        return "telemetry executed " + std::to_string(t.executed) + ", model " +
               std::to_string(m_.executed) +
               " (digest differs: " + (t.command_digest != m_.digest ? "yes" : "no") + ")";
      if (t.rx_overruns != m_.overruns) return "telemetry rx_overruns differs";
      if (t.checking_seq != m_.check_seq)
        return "telemetry checking_seq " + std::to_string(t.checking_seq) + ", model " +
               std::to_string(m_.check_seq);
      if (m_.check_seq != 0 && t.last_seq >= m_.check_seq)
        return "telemetry last_seq " + std::to_string(t.last_seq) +
               " claims the MoveToPose under check took effect";
    }
    hal_.inbox.clear();
    return "";
  }

  // ---- commands ----
  struct Generated {
    armlink_Command cmd = armlink_Command_init_zero;
    Expect expect;
    Motion motion = Motion::kNone;
    float target[kMaxJoints] = {};
    armfw::ArmConfig cfg;  // SetConfig: what is applied if accepted
    bool grips = false;
  };

  void random_speed(float* s, Generated* g) {
    const int r = int(rng_() % 10);
    if (r < 3) {
      *s = 0;
    } else if (r < 8) {
      *s = uni(0.05f, 1.0f);
    } else {
      const float bad[] = {-0.5f, kNaN, 1.5f, kInf, -kInf, 1.001f, -1e-6f};
      *s = bad[rng_() % 7];
      if (g->expect.kind == Expect::kAck)
        g->expect = {Expect::kNack, armlink_NackReason_NACK_MALFORMED, "speed_scale"};
    }
  }

  Generated gen_move_joints() {
    Generated g;
    g.cmd.which_body = armlink_Command_move_joints_tag;
    armlink_MoveJoints& mj = g.cmd.body.move_joints;
    mj.q_count = 6;
    for (int i = 0; i < kMaxJoints; ++i) {
      const armfw::JointConfig& j = m_.cfg.joints[i];
      // Mostly short moves around the middle of the range, now and then to a limit.
      mj.q[i] = chance(10) ? (chance(50) ? j.q_min : j.q_max)
                           : std::fmax(j.q_min, std::fmin(j.q_max, uni(-0.8f, 0.8f)));
      g.target[i] = mj.q[i];
    }
    g.motion = Motion::kJoint;
    const int r = int(rng_() % 20);
    if (r == 0) {
      mj.q_count = 5;
      g.expect = {Expect::kNack, armlink_NackReason_NACK_MALFORMED, "joint values"};
    } else if (r == 1) {
      mj.q[2] = kNaN;
      g.expect = {Expect::kNack, armlink_NackReason_NACK_MALFORMED, "q3"};
    } else if (r == 2) {
      mj.q[4] = m_.cfg.joints[4].q_max + 0.1f;
      g.expect = {Expect::kNack, armlink_NackReason_NACK_OUT_OF_LIMITS, "q5"};
    }
    random_speed(&mj.speed_scale, &g);
    return g;
  }

  Generated gen_move_to_pose() {
    Generated g;
    g.cmd.which_body = armlink_Command_move_to_pose_tag;
    armlink_MoveToPose& m = g.cmd.body.move_to_pose;
    m.has_target = m.target.has_position = m.target.has_orientation = true;
    m.target.position = {uni(0.12f, 0.26f), uni(-0.12f, 0.12f), uni(0.02f, 0.14f)};
    m.target.orientation = {0, 1, 0, 0};
    m.approach = uni(0, 0.06f);
    m.retreat = uni(0, 0.06f);
    m.grip = chance(70);
    g.grips = m.grip;
    if (chance(20)) {
      m.has_place = m.place.has_position = m.place.has_orientation = true;
      m.place.position = {uni(0.10f, 0.22f), uni(-0.2f, 0.2f), uni(0.05f, 0.12f)};
      m.place.orientation = {0, 1, 0, 0};
    }
    g.motion = Motion::kGrasp;
    g.expect = {Expect::kIkDependent, armlink_NackReason_NACK_NONE, nullptr};
    switch (rng_() % 24) {
      case 0:
        m.target.position.y = kNaN;
        g.expect = {Expect::kNack, armlink_NackReason_NACK_MALFORMED, "target.position"};
        break;
      case 1:
        m.target.orientation = {0.5f, 0.5f, 0, 0};
        g.expect = {Expect::kNack, armlink_NackReason_NACK_BAD_QUATERNION, "target.orientation"};
        break;
      case 2:
        m.approach = chance(50) ? -0.01f : kNaN;
        g.expect = {Expect::kNack, armlink_NackReason_NACK_MALFORMED, "approach"};
        break;
      case 3:
        m.retreat = chance(50) ? 3.0f : kInf;
        g.expect = {Expect::kNack, armlink_NackReason_NACK_MALFORMED, "retreat"};
        break;
      case 4:
        m.has_target = false;
        g.expect = {Expect::kNack, armlink_NackReason_NACK_MALFORMED, "target"};
        break;
      default:
        break;
    }
    const Expect before = g.expect;
    g.expect.kind = Expect::kAck;  // lets random_speed record a speed refusal
    random_speed(&m.speed_scale, &g);
    if (g.expect.kind == Expect::kAck || before.kind == Expect::kNack) g.expect = before;
    return g;
  }

  Generated gen_set_config() {
    Generated g;
    g.cmd.which_body = armlink_Command_set_config_tag;
    g.cfg = m_.cfg;
    armfw::ArmConfig& c = g.cfg;
    switch (rng_() % 8) {
      case 0:
        c = armfw::default_arm_config();
        break;
      case 1:
      case 2: {  // tighter or wider limits around home (0); may exclude the current position
        const int j = int(rng_() % kMaxJoints);
        c.joints[j].q_min = -uni(0.2f, 2.3f);
        c.joints[j].q_max = uni(0.2f, 2.3f);
        break;
      }
      case 3:
        for (auto& j : c.joints) j.v_max = uni(0.5f, 3.0f);
        break;
      case 4:
        c.heartbeat_timeout_ms = uint16_t(50 + rng_() % 1200);
        break;
      case 5:
        c.telemetry_period_ms = uint16_t(rng_() % 4 == 0 ? 0 : 10 + rng_() % 200);
        break;
      default:
        break;
    }
    g.cmd.body.set_config.has_config = true;
    armfw::config_to_wire(c, &g.cmd.body.set_config.config);
    g.cmd.body.set_config.persist = chance(20);
    armlink_ArmConfig& w = g.cmd.body.set_config.config;
    const int r = int(rng_() % 12);
    if (r == 0) {
      w.gripper_open_us = kNaN;
      g.expect = {Expect::kNack, armlink_NackReason_NACK_BAD_CONFIG, "gripper_open_us"};
    } else if (r == 1) {
      std::swap(w.joints[2].q_min, w.joints[2].q_max);
      g.expect = {Expect::kNack, armlink_NackReason_NACK_BAD_CONFIG, "joints[2].q_min"};
    } else if (r == 2) {
      w.joints[1].dh.alpha = 0.7f;
      g.expect = {Expect::kNack, armlink_NackReason_NACK_UNSUPPORTED_ARM, nullptr};
    } else if (r == 3) {
      w.heartbeat_timeout_ms = 20;
      g.expect = {Expect::kNack, armlink_NackReason_NACK_BAD_CONFIG, "heartbeat_timeout_ms"};
    }
    return g;
  }

  Generated generate() {
    Generated g;
    switch (rng_() % 12) {
      case 0:
      case 1:
      case 2:
        return gen_move_joints();
      case 3:
        return gen_move_to_pose();
      case 4:
        g.cmd.which_body = armlink_Command_home_tag;
        g.motion = Motion::kHoming;
        for (int i = 0; i < kMaxJoints; ++i) g.target[i] = m_.cfg.joints[i].home;
        return g;
      case 5:
        g.cmd.which_body = armlink_Command_grip_tag;
        g.cmd.body.grip.close = chance(50);
        return g;
      case 6:
        g.cmd.which_body = armlink_Command_stop_tag;
        return g;
      case 7:
        g.cmd.which_body = chance(30) ? armlink_Command_estop_tag : armlink_Command_reset_tag;
        return g;
      case 8:
        g.cmd.which_body = armlink_Command_reset_tag;
        return g;
      case 9:
        return gen_set_config();
      case 10:
        g.cmd.which_body = armlink_Command_get_status_tag;
        g.expect.kind = Expect::kTelemetry;
        return g;
      default:
        g.cmd.which_body = armlink_Command_get_config_tag;
        g.expect.kind = Expect::kConfig;
        return g;
    }
  }

  void start_move(const Generated& g) {
    m_.state = armlink_ArmState_STATE_MOVING;
    m_.phase = g.cmd.which_body == armlink_Command_home_tag ? armlink_MotionPhase_PHASE_HOMING
                                                            : armlink_MotionPhase_PHASE_JOINT_MOVE;
    m_.motion = g.motion;
    std::copy(g.target, g.target + kMaxJoints, m_.target);
    m_.clear_transient();
  }

  // The model's verdict on an executed command: the expected reply, with the model updated as
  // the command takes effect (refusals leave it untouched).
  Expect execute_in_model(const Generated& g) {
    const pb_size_t tag = g.cmd.which_body;
    const bool motion_cmd = tag == armlink_Command_move_joints_tag ||
                            tag == armlink_Command_move_to_pose_tag ||
                            tag == armlink_Command_home_tag || tag == armlink_Command_grip_tag;
    if (motion_cmd &&
        (m_.state == armlink_ArmState_STATE_ESTOP || m_.state == armlink_ArmState_STATE_FAULT))
      return {Expect::kNack, armlink_NackReason_NACK_BAD_STATE, "Reset"};
    const bool moving =
        m_.state == armlink_ArmState_STATE_MOVING || m_.state == armlink_ArmState_STATE_STOPPING;
    switch (tag) {
      case armlink_Command_move_joints_tag:
      case armlink_Command_home_tag:
        if (g.expect.kind == Expect::kNack) return g.expect;
        if (moving) {
          pending_ = g;
          return {Expect::kBlendDependent, armlink_NackReason_NACK_NONE, nullptr};
        }
        start_move(g);
        return {};
      case armlink_Command_move_to_pose_tag:
        if (g.expect.kind == Expect::kNack) return g.expect;
        if (moving) return {Expect::kNack, armlink_NackReason_NACK_BUSY, "moving"};
        return {Expect::kIkDependent, armlink_NackReason_NACK_NONE, nullptr};
      case armlink_Command_grip_tag:
        if (m_.motion == Motion::kGrasp) m_.begin_stop();
        m_.gripper = g.cmd.body.grip.close;
        return {};
      case armlink_Command_stop_tag:
        m_.begin_stop();
        return {};
      case armlink_Command_estop_tag:
        m_.state = armlink_ArmState_STATE_ESTOP;
        m_.phase = armlink_MotionPhase_PHASE_NONE;
        m_.motion = Motion::kNone;
        return {};
      case armlink_Command_reset_tag:
        if (m_.state == armlink_ArmState_STATE_ESTOP || m_.state == armlink_ArmState_STATE_FAULT ||
            m_.state == armlink_ArmState_STATE_STOPPED) {
          m_.state = armlink_ArmState_STATE_IDLE;
          m_.fault = armlink_FaultCode_FAULT_NONE;
        }
        m_.clear_transient();
        return {};
      case armlink_Command_set_config_tag: {
        if (moving) return {Expect::kNack, armlink_NackReason_NACK_BUSY, "stop"};
        if (g.expect.kind == Expect::kNack) return g.expect;
        for (int i = 0; i < kMaxJoints; ++i)
          if (arm().q_cmd()[i] < g.cfg.joints[i].q_min ||
              arm().q_cmd()[i] > g.cfg.joints[i].q_max) {
            field_ = "q" + std::to_string(i + 1) + "=";
            return {Expect::kNack, armlink_NackReason_NACK_OUT_OF_LIMITS, field_.c_str()};
          }
        m_.cfg = g.cfg;
        if (g.cmd.body.set_config.persist && !hal_.persist_ok)
          return {Expect::kNack, armlink_NackReason_NACK_FLASH, "flash"};
        return {};
      }
      default:
        return g.expect;
    }
  }

  std::string command(uint32_t seq) {
    Generated g = generate();
    return send_command(seq, g, true);
  }

  // Sends g with `seq`; `fresh`: seq is the next one (advance the host's counter when executed).
  std::string send_command(uint32_t seq, const Generated& g, bool fresh) {
    hal_.persist_ok = chance(80);
    armlink_Packet p = armlink_Packet_init_zero;
    p.seq = seq;
    p.which_body = armlink_Packet_command_tag;
    p.body.command = g.cmd;
    uint8_t payload[armlink::kMaxPayload];
    const size_t plen = armlink::packet_encode(p, payload, sizeof payload);
    float q_before[kMaxJoints];
    std::copy(arm().q_cmd(), arm().q_cmd() + kMaxJoints, q_before);

    // The model's session verdict (§4.3).
    enum { kExec, kDup, kIgnore, kNotConnected, kPending } verdict;
    if (!m_.connected()) {
      verdict = kNotConnected;
    } else if (seq == m_.last_exec + 1) {
      verdict = kExec;
    } else if (seq <= m_.last_exec && seq != 0 && m_.cache[seq % 8].seq == seq) {
      verdict = m_.cache[seq % 8].pending ? kPending : kDup;
    } else {
      verdict = kIgnore;
    }
    const bool gripper_before = m_.gripper;
    Expect e;
    uint32_t cancels = 0;  // the check this command ends, if it is accepted
    if (verdict == kExec) {
      ++m_.executed;
      m_.digest = armlink::crc32c(payload, plen, m_.digest);
      e = execute_in_model(g);
      // Every accepted command but GetStatus and GetConfig ends a check under way (a SetConfig
      // answered FLASH was applied: accepted).
      const bool accepted =
          e.kind != Expect::kNack || e.reason == armlink_NackReason_NACK_FLASH;
      if (m_.check_seq != 0 && accepted && e.kind != Expect::kTelemetry &&
          e.kind != Expect::kConfig)
        cancels = m_.check_seq;
    }
    hal_.inbox.clear();
    send(p, m_.connected());
    ++executed_total_;

    // Find the reply to seq, if any.
    const armlink_Reply* reply = nullptr;
    for (const armlink_Packet& q : hal_.inbox)
      if (q.which_body == armlink_Packet_reply_tag && q.ack == seq) reply = &q.body.reply;

    for (int i = 0; i < kMaxJoints; ++i)
      if (arm().q_cmd()[i] != q_before[i]) return "a command moved an output at once";

    if (cancels) {
      const armlink_Reply* c = nullptr;
      size_t at_c = 0, at_r = 0;
      for (size_t i = 0; i < hal_.inbox.size(); ++i) {
        const armlink_Packet& q = hal_.inbox[i];
        if (q.which_body != armlink_Packet_reply_tag) continue;
        if (q.ack == cancels) c = &q.body.reply, at_c = i;
        if (q.ack == seq) at_r = i;
      }
      std::string err = expect_cancelled(c, cancels, ("seq " + std::to_string(seq)).c_str());
      if (!err.empty()) return err + " (command " + std::to_string(g.cmd.which_body) + ")";
      if (reply && at_r < at_c) return "a cancelled check answered after the command that ended it";
    }
    switch (verdict) {
      case kPending:
        if (reply) return "a retransmission of a MoveToPose under check was answered";
        ++pending_dups_;
        break;
      case kNotConnected:
        if (!reply || reply->which_body != armlink_Reply_nack_tag ||
            reply->body.nack.reason != armlink_NackReason_NACK_NOT_CONNECTED)
          return "command without a session not refused with NOT_CONNECTED";
        break;
      case kIgnore:
        if (reply) return "a command out of order was answered (seq " + std::to_string(seq) + ")";
        break;
      case kDup:
        if (!reply) return "a duplicate got no answer";
        if (encode_reply(*reply) != m_.cache[seq % 8].reply)
          return "a duplicate's answer differs from the first";
        break;
      case kExec: {
        if (!reply && e.kind == Expect::kIkDependent) {
          // Accepted for checking: the reply comes from a later tick.
          m_.last_exec = seq;
          m_.cache[seq % 8] = {seq, {}, true};
          m_.check_seq = seq;
          m_.check_since_ms = fw_->uptime_ms();
          m_.check_grips = g.grips;
          check_gen_ = g;
          last_.cmd[seq % 16] = g.cmd;
          ++last_.count;
          if (fresh) ++next_seq_;
          break;
        }
        if (!reply) return "an executed command got no answer";
        std::string err = check_reply(*reply, e, g, false);
        if (!err.empty()) return err + " (command " + std::to_string(g.cmd.which_body) + ")";
        m_.last_exec = seq;
        m_.cache[seq % 8] = {seq, encode_reply(*reply)};
        last_.cmd[seq % 16] = g.cmd;
        ++last_.count;
        if (fresh) ++next_seq_;
        break;
      }
    }
    if (verdict != kExec) m_.gripper = gripper_before;
    const std::string err = compare("after command");
    if (!err.empty()) return err + " (command " + std::to_string(g.cmd.which_body) + ")";
    hal_.inbox.clear();
    return "";
  }

  // A NACK_CANCELLED for the check `cs`, naming what ended it; the model drops the check and
  // caches the reply.
  std::string expect_cancelled(const armlink_Reply* r, uint32_t cs, const char* by) {
    if (!r) return "the check of MoveToPose " + std::to_string(cs) + " ended without a reply";
    if (r->which_body != armlink_Reply_nack_tag ||
        r->body.nack.reason != armlink_NackReason_NACK_CANCELLED)
      return "the ended check of MoveToPose " + std::to_string(cs) + " not answered CANCELLED";
    if (std::string(r->body.nack.detail).find(by) == std::string::npos)
      return std::string("CANCELLED detail '") + r->body.nack.detail + "' does not name " + by;
    m_.check_seq = 0;
    if (m_.cache[cs % 8].seq == cs) m_.cache[cs % 8] = {cs, encode_reply(*r), false};
    ++checks_cancelled_;
    return "";
  }

  // deferred: the reply of a MoveToPose whose check ran over the ticks (else it came at once:
  // then it can only be a refusal, the check cannot have run yet).
  std::string check_reply(const armlink_Reply& r, const Expect& e, const Generated& g,
                          bool deferred) {
    switch (e.kind) {
      case Expect::kAck:
        if (r.which_body != armlink_Reply_ack_tag)
          return std::string("expected Ack, got ") +
                 (r.which_body == armlink_Reply_nack_tag ? r.body.nack.detail : "other");
        return "";
      case Expect::kNack:
        if (r.which_body != armlink_Reply_nack_tag) return "expected a Nack, got an answer";
        if (r.body.nack.reason != e.reason)
          return "Nack reason " + std::to_string(r.body.nack.reason) + ", model " +
                 std::to_string(e.reason) + " (" + r.body.nack.detail + ")";
        if (e.field && std::string(r.body.nack.detail).find(e.field) == std::string::npos)
          return std::string("Nack detail '") + r.body.nack.detail + "' does not name " + e.field;
        return "";
      case Expect::kTelemetry:
        if (r.which_body != armlink_Reply_telemetry_tag) return "GetStatus: no telemetry";
        if (r.body.telemetry.checking_seq != m_.check_seq)
          return "GetStatus: checking_seq differs from the model";
        if (m_.check_seq != 0 && r.body.telemetry.last_seq >= m_.check_seq)
          return "GetStatus: last_seq claims the MoveToPose under check took effect";
        if (r.body.telemetry.executed != m_.executed ||
            r.body.telemetry.command_digest != m_.digest)
          return "GetStatus: executed/digest differ from the model";
        return "";
      case Expect::kConfig:
        if (r.which_body != armlink_Reply_config_tag) return "GetConfig: no config";
        for (int i = 0; i < kMaxJoints; ++i)
          if (r.body.config.joints[i].q_min != m_.cfg.joints[i].q_min ||
              r.body.config.joints[i].q_max != m_.cfg.joints[i].q_max ||
              r.body.config.joints[i].v_max != m_.cfg.joints[i].v_max)
            return "GetConfig differs from the configuration the model applied";
        if (r.body.config.heartbeat_timeout_ms != m_.cfg.heartbeat_timeout_ms)
          return "GetConfig heartbeat differs";
        return "";
      case Expect::kBlendDependent:
        if (r.which_body == armlink_Reply_ack_tag) {
          start_move(pending_);
          return "";
        }
        if (r.which_body == armlink_Reply_nack_tag &&
            r.body.nack.reason == armlink_NackReason_NACK_OUT_OF_LIMITS &&
            std::string(r.body.nack.detail).find("braking") != std::string::npos) {
          ++blend_refusals_;
          return "";
        }
        return "a blended joint move got neither Ack nor a braking refusal";
      case Expect::kIkDependent:
        if (r.which_body == armlink_Reply_ack_tag) {
          if (!deferred) return "MoveToPose acked before its check ran";
          m_.state = armlink_ArmState_STATE_MOVING;
          m_.phase = armlink_MotionPhase_PHASE_TO_PREGRASP;
          m_.motion = Motion::kGrasp;
          m_.grasp_grips = g.grips;
          m_.clear_transient();
          ++grasps_;
          return "";
        }
        if (r.which_body != armlink_Reply_nack_tag) return "MoveToPose: neither Ack nor Nack";
        switch (r.body.nack.reason) {
          case armlink_NackReason_NACK_OUT_OF_LIMITS:
          case armlink_NackReason_NACK_UNREACHABLE:
          case armlink_NackReason_NACK_ORIENTATION:
          case armlink_NackReason_NACK_ALL_BRANCHES_LIMITED:
          case armlink_NackReason_NACK_SINGULAR_PATH:
            return "";
          default:
            return std::string("MoveToPose refused for an undocumented reason: ") +
                   r.body.nack.detail;
        }
    }
    return "";
  }

  std::string duplicate() {
    if (m_.last_exec == 0 || !last_.count) return command(next_seq_);
    // A retransmission of one of the last commands (some beyond the reply cache).
    const uint32_t back = uint32_t(rng_() % 10);
    if (back >= m_.last_exec) return "";
    // Often the MoveToPose under check, as a host whose answer is late resends it.
    const uint32_t seq = m_.check_seq != 0 && chance(50) ? m_.check_seq : m_.last_exec - back;
    Generated g = generate();  // the body is irrelevant to a duplicate: never executed
    g.cmd = last_.cmd[seq % 16];
    return send_command(seq, g, false);
  }

  std::string reorder() {
    // The next command is lost (or overtaken): the one after it arrives first and is ignored;
    // the retransmission of the first fills the gap; then the second is executed in order.
    if (!m_.connected()) return command(next_seq_);
    const uint32_t a = next_seq_;
    Generated ga = generate(), gb = generate();
    std::string e = send_command(a + 1, gb, false);
    if (!e.empty()) return "reorder, early second: " + e;
    e = run_ticks(int(rng_() % 5), true);
    if (!e.empty()) return e;
    e = send_command(a, ga, true);
    if (!e.empty()) return "reorder, first: " + e;
    // ga may have been refused or accepted; gb is re-generated against the new model state.
    gb = generate();
    e = send_command(a + 1, gb, true);
    if (!e.empty()) return "reorder, second: " + e;
    return "";
  }

  std::string corrupted() {
    Generated g = generate();
    armlink_Packet p = armlink_Packet_init_zero;
    p.seq = next_seq_;
    p.which_body = armlink_Packet_command_tag;
    p.body.command = g.cmd;
    uint8_t frame[armlink::kMaxFrame];
    const size_t n = armlink::packet_to_frame(p, frame, sizeof frame);
    const size_t at = 1 + rng_() % (n - 2);
    frame[at] ^= uint8_t(1 + rng_() % 255);
    hal_.inbox.clear();
    const uint32_t before = fw_->arm().last_seq();
    send_frame(frame, n);
    if (fw_->arm().last_seq() != before) return "a corrupted frame was executed";
    for (const armlink_Packet& q : hal_.inbox)
      if (q.which_body == armlink_Packet_reply_tag && q.ack != 0)
        return "a corrupted frame was answered";
    hal_.inbox.clear();
    return compare("after a corrupted frame");
  }

  std::string hello(uint32_t id, uint32_t req) {
    bool fresh = false;
    m_.hello(id, req, &fresh);
    if (fresh) next_seq_ = 1;
    armlink_Packet p = armlink_Packet_init_zero;
    p.which_body = armlink_Packet_hello_tag;
    p.body.hello.protocol_version = armlink_ProtocolVersion_PROTOCOL_VERSION_CURRENT;
    p.body.hello.session_id = id;
    p.body.hello.heartbeat_timeout_ms = req;
    hal_.inbox.clear();
    send(p, true);
    bool answered = false;
    for (const armlink_Packet& q : hal_.inbox)
      if (q.which_body == armlink_Packet_hello_reply_tag && q.body.hello_reply.session_id == id) {
        answered = true;
        if (q.body.hello_reply.heartbeat_timeout_ms != m_.timeout())
          return "HelloReply watchdog " + std::to_string(q.body.hello_reply.heartbeat_timeout_ms) +
                 ", model " + std::to_string(m_.timeout());
      }
    if (!answered) return "Hello not answered";
    hal_.inbox.clear();
    return compare("after Hello");
  }

  std::string wrong_version_hello() {
    armlink_Packet p = armlink_Packet_init_zero;
    p.which_body = armlink_Packet_hello_tag;
    p.body.hello.protocol_version = 7;
    p.body.hello.session_id = fresh_id();
    hal_.inbox.clear();
    send(p, false);  // opens no session and does not feed the watchdog
    hal_.inbox.clear();
    return compare("after a Hello of another version");
  }

  std::mt19937 rng_;
  ModelHal hal_;
  std::unique_ptr<armfw::Firmware> fw_;
  Model m_;
  uint32_t next_seq_ = 1;
  std::string field_;  // storage for an Expect's field name built at run time
  uint32_t last_heartbeat_ms_ = 0;
  float prev_q_[kMaxJoints] = {}, prev_qd_[kMaxJoints] = {};
  struct {
    int count = 0;
    armlink_Command cmd[16];
  } last_;
  uint64_t limit_faults_ = 0, blend_refusals_ = 0;
  Generated pending_;
  Generated check_gen_;  // the MoveToPose under check
  uint64_t checks_done_ = 0, checks_cancelled_ = 0, pending_dups_ = 0;
  static constexpr uint32_t kCheckDeadlineMs = 100;
  uint64_t ticks_ = 0, executed_total_ = 0, grasps_ = 0, moves_done_ = 0, watchdogs_ = 0;
};

uint32_t seed_from_env() {
  const char* e = std::getenv("SG_MODEL_SEED");
  if (e && *e) return uint32_t(std::strtoul(e, nullptr, 0));
  return std::random_device{}();
}

long steps_from_env() {
  const char* e = std::getenv("SG_MODEL_STEPS");
  return e && *e ? std::atol(e) : 100000;
}

TEST(ProtocolModel, RandomCommandSequencesAgreeWithTheModel) {
  const uint32_t seed = seed_from_env();
  const long steps = steps_from_env();
  std::printf("protocol model: seed %u, %ld steps (repeat with SG_MODEL_SEED=%u)\n", seed, steps,
              seed);
  std::fflush(stdout);
  RecordProperty("seed", std::to_string(seed));
  ModelRun run(seed);
  for (long k = 0; k < steps; ++k) {
    const std::string e = run.step();
    ASSERT_EQ(e, "") << "step " << k << " of seed " << seed << " (SG_MODEL_SEED=" << seed << ")";
  }
  std::printf(
      "protocol model: %llu ticks, %llu commands sent, %llu MoveToPose checks answered (%llu "
      "grasps), %llu checks cancelled, %llu retransmissions of one under check, %llu moves done, %llu "
      "watchdog stops, %llu limit faults while stopping, %llu blends refused (braking past a "
      "limit)\n",
      (unsigned long long)run.ticks(), (unsigned long long)run.executed_total(),
      (unsigned long long)run.checks_done(), (unsigned long long)run.grasps_accepted(),
      (unsigned long long)run.checks_cancelled(), (unsigned long long)run.pending_duplicates(),
      (unsigned long long)run.moves_done(),
      (unsigned long long)run.watchdog_stops(), (unsigned long long)run.limit_faults(),
      (unsigned long long)run.blend_refusals());
  // The run exercised what it claims to.
  EXPECT_GT(run.grasps_accepted(), 0u);
  EXPECT_GT(run.checks_cancelled(), 0u);
  EXPECT_GT(run.pending_duplicates(), 0u);
  EXPECT_GT(run.moves_done(), 0u);
  EXPECT_GT(run.watchdog_stops(), 0u);
}

}  // namespace
