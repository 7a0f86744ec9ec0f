// Random armlink packets of every message type, for round-trip, stream and fuzz tests.
#pragma once

#include <cstring>
#include <random>

#include "armlink.pb.h"

namespace sg::test {

class PacketGen {
 public:
  explicit PacketGen(uint32_t seed) : rng_(seed) {}

  float f() { return std::uniform_real_distribution<float>(-10.f, 10.f)(rng_); }
  uint32_t u(uint32_t hi = 0xFFFFFFFFu) {
    return std::uniform_int_distribution<uint32_t>(0, hi)(rng_);
  }
  bool b() { return u(1) == 1; }
  void str(char* s, size_t cap) {
    const size_t n = u(uint32_t(cap - 1));
    for (size_t i = 0; i < n; ++i) s[i] = char('a' + u(25));
    s[n] = 0;
  }
  armlink_Pose pose() {
    armlink_Pose p = armlink_Pose_init_zero;
    p.has_position = true;
    p.position = {f(), f(), f()};
    p.has_orientation = true;
    p.orientation = {f(), f(), f(), f()};
    return p;
  }

  // Body kinds: 0 Hello, 1 HelloReply, 2 Heartbeat, 3..12 Command kinds, 13..16 Reply kinds.
  static constexpr int kKinds = 17;

  armlink_Packet make(int kind) {
    armlink_Packet p = armlink_Packet_init_zero;
    p.seq = u();
    p.ack = u();
    if (kind == 0) {
      p.which_body = armlink_Packet_hello_tag;
      p.body.hello = {u(), u(), u()};
    } else if (kind == 1) {
      p.which_body = armlink_Packet_hello_reply_tag;
      auto& h = p.body.hello_reply;
      h.protocol_version = u();
      h.session_id = u();
      str(h.firmware_build, sizeof h.firmware_build);
      str(h.arm_model, sizeof h.arm_model);
      h.joint_count = u(6);
      h.last_fault = u(6);
      h.max_payload = u(1000);
    } else if (kind == 2) {
      p.which_body = armlink_Packet_heartbeat_tag;
      p.body.heartbeat.uptime_ms = u();
    } else if (kind < 13) {
      p.which_body = armlink_Packet_command_tag;
      command(kind - 3, &p.body.command);
    } else {
      p.which_body = armlink_Packet_reply_tag;
      reply(kind - 13, &p.body.reply);
    }
    return p;
  }

  void command(int k, armlink_Command* c) {
    *c = armlink_Command_init_zero;
    switch (k) {
      case 0: {
        c->which_body = armlink_Command_move_to_pose_tag;
        auto& m = c->body.move_to_pose;
        m.has_target = true;
        m.target = pose();
        m.approach = f();
        m.retreat = f();
        m.grip = b();
        m.has_place = b();
        if (m.has_place) m.place = pose();
        m.speed_scale = f();
        break;
      }
      case 1: {
        c->which_body = armlink_Command_move_joints_tag;
        auto& m = c->body.move_joints;
        m.q_count = pb_size_t(u(6));
        for (int i = 0; i < m.q_count; ++i) m.q[i] = f();
        m.speed_scale = f();
        break;
      }
      case 2:
        c->which_body = armlink_Command_grip_tag;
        c->body.grip.close = b();
        break;
      case 3:
        c->which_body = armlink_Command_home_tag;
        break;
      case 4:
        c->which_body = armlink_Command_stop_tag;
        break;
      case 5:
        c->which_body = armlink_Command_estop_tag;
        break;
      case 6: {
        c->which_body = armlink_Command_set_config_tag;
        c->body.set_config.has_config = true;
        config(&c->body.set_config.config);
        c->body.set_config.persist = b();
        break;
      }
      case 7:
        c->which_body = armlink_Command_get_config_tag;
        break;
      case 8:
        c->which_body = armlink_Command_get_status_tag;
        break;
      default:
        c->which_body = armlink_Command_reset_tag;
        break;
    }
  }

  void config(armlink_ArmConfig* c) {
    *c = armlink_ArmConfig_init_zero;
    str(c->arm_model, sizeof c->arm_model);
    c->joints_count = pb_size_t(u(6));
    for (int i = 0; i < c->joints_count; ++i) {
      auto& j = c->joints[i];
      j.has_dh = true;
      j.dh = {f(), f(), f(), f()};
      float* vals[] = {
          &j.q_min,        &j.q_max,       &j.v_max,      &j.a_max,           &j.j_max,
          &j.direction,    &j.home,        &j.servo_zero, &j.servo_center_us, &j.servo_us_per_rad,
          &j.servo_min_us, &j.servo_max_us};
      for (float* v : vals) *v = f();
    }
    c->has_base = true;
    c->base = pose();
    c->has_tool = true;
    c->tool = pose();
    c->gripper_open_us = f();
    c->gripper_closed_us = f();
    c->gripper_time_s = f();
    c->servo_rate_hz = u(400);
    c->telemetry_period_ms = u(1000);
    c->heartbeat_timeout_ms = u(5000);
  }

  void reply(int k, armlink_Reply* r) {
    *r = armlink_Reply_init_zero;
    switch (k) {
      case 0:
        r->which_body = armlink_Reply_ack_tag;
        r->body.ack.seq = u();
        break;
      case 1:
        r->which_body = armlink_Reply_nack_tag;
        r->body.nack.seq = u();
        r->body.nack.reason = armlink_NackReason(u(14));
        str(r->body.nack.detail, sizeof r->body.nack.detail);
        break;
      case 2: {
        r->which_body = armlink_Reply_telemetry_tag;
        auto& t = r->body.telemetry;
        t.uptime_ms = u();
        t.state = armlink_ArmState(u(6));
        t.phase = armlink_MotionPhase(u(9));
        t.q_count = t.qd_count = t.q_cmd_count = 6;
        for (int i = 0; i < 6; ++i) {
          t.q[i] = f();
          t.qd[i] = f();
          t.q_cmd[i] = f();
        }
        t.gripper_closed = b();
        t.fault = armlink_FaultCode(u(6));
        t.last_seq = u();
        t.rx_errors = u();
        t.has_tcp = true;
        t.tcp = pose();
        t.motion_remaining_s = f();
        t.executed = u();
        t.command_digest = u();
        t.rx_overruns = u();
        t.checking_seq = u();
        break;
      }
      default:
        r->which_body = armlink_Reply_config_tag;
        config(&r->body.config);
        break;
    }
  }

  std::mt19937& rng() { return rng_; }

 private:
  std::mt19937 rng_;
};

}  // namespace sg::test
