// The firmware core driven the way a host drives it, with no pty and no clock: frames in
// through Firmware::on_rx, one Firmware::tick per emulated millisecond, and every frame the
// firmware writes decoded back into packets so a test can read replies and telemetry.
//
//   sg::fwtest::Rig rig;              // boots with the default configuration
//   rig.hello(42);                    // opens a session
//   auto r = rig.command(cmd);        // next seq; returns the reply that acks it
//   rig.ticks(100);                   // 100 ms, heartbeats from the host included
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <optional>
#include <vector>

#include "codec/frame.hpp"
#include "codec/packet.hpp"
#include "core/firmware.hpp"

namespace sg::fwtest {

class RecordingHal final : public armfw::Hal {
 public:
  size_t serial_write(const uint8_t* data, size_t n) override {
    for (size_t i = 0; i < n; ++i) {
      if (!deframer_.push(data[i])) continue;
      armlink_Packet p;
      if (armlink::packet_from_payload(deframer_.payload(), deframer_.size(), &p)) out.push_back(p);
    }
    return n;
  }
  void set_servo_pulses(const float us[armfw::kServoChannels]) override {
    for (int i = 0; i < armfw::kServoChannels; ++i) pulses[i] = us[i];
    ++pulse_frames;
  }
  uint32_t rx_overruns() override { return overruns; }
  bool persist_config(const uint8_t* blob, size_t n) override {
    stored.assign(blob, blob + n);
    return persist_ok;
  }

  std::vector<armlink_Packet> out;  // everything the firmware sent, decoded
  float pulses[armfw::kServoChannels] = {};
  int pulse_frames = 0;
  std::vector<uint8_t> stored;
  bool persist_ok = true;
  uint32_t overruns = 0;  // what the "driver" has lost so far

 private:
  armlink::Deframer deframer_;
};

inline armlink_Command move_joints(std::initializer_list<float> q, float speed = 0) {
  armlink_Command c = armlink_Command_init_zero;
  c.which_body = armlink_Command_move_joints_tag;
  for (float v : q) c.body.move_joints.q[c.body.move_joints.q_count++] = v;
  c.body.move_joints.speed_scale = speed;
  return c;
}

inline armlink_Command simple(pb_size_t tag) {
  armlink_Command c = armlink_Command_init_zero;
  c.which_body = tag;
  return c;
}

// A grasp the default desktop arm reaches from home: tool pointing down, 5 cm approach.
inline armlink_Command grasp(float x = 0.20f, float y = 0.05f, float z = 0.05f) {
  armlink_Command c = armlink_Command_init_zero;
  c.which_body = armlink_Command_move_to_pose_tag;
  armlink_MoveToPose& m = c.body.move_to_pose;
  m.has_target = true;
  m.target.has_position = true;
  m.target.position = {x, y, z};
  m.target.has_orientation = true;
  m.target.orientation = {0, 1, 0, 0};
  m.approach = 0.05f;
  m.retreat = 0.05f;
  m.grip = true;
  return c;
}

class Rig {
 public:
  Rig() : fw_(std::make_unique<armfw::Firmware>(hal)) { fw_->boot(nullptr, 0); }

  // Sends a packet as the host would (framed, CRC, COBS).
  void send(const armlink_Packet& p) {
    uint8_t frame[armlink::kMaxFrame];
    const size_t n = armlink::packet_to_frame(p, frame, sizeof frame);
    ASSERT_GT(n, 0u);
    fw_->on_rx(frame, n);
  }

  // Opens (or repeats) a session; returns the HelloReply that answers it.
  std::optional<armlink_HelloReply> hello(uint32_t session_id, uint32_t timeout_ms = 0) {
    armlink_Packet p = armlink_Packet_init_zero;
    p.which_body = armlink_Packet_hello_tag;
    p.body.hello.protocol_version = armlink_ProtocolVersion_PROTOCOL_VERSION_CURRENT;
    p.body.hello.session_id = session_id;
    p.body.hello.heartbeat_timeout_ms = timeout_ms;
    const size_t from = hal.out.size();
    send(p);
    for (size_t i = from; i < hal.out.size(); ++i)
      if (hal.out[i].which_body == armlink_Packet_hello_reply_tag &&
          hal.out[i].body.hello_reply.session_id == session_id) {
        if (session_id != session_) seq_ = 0;
        session_ = session_id;
        return hal.out[i].body.hello_reply;
      }
    return std::nullopt;
  }

  void heartbeat() {
    armlink_Packet p = armlink_Packet_init_zero;
    p.which_body = armlink_Packet_heartbeat_tag;
    send(p);
  }

  // Sends `c` with the next sequence number; returns the reply that answers it.
  armlink_Reply command(const armlink_Command& c) { return command_seq(++seq_, c); }

  // A MoveToPose is answered when its check is over, a few dozen ticks later (docs/protocol.md
  // §5): for one, the rig runs the ticks (with heartbeats) until its reply arrives.
  armlink_Reply command_seq(uint32_t seq, const armlink_Command& c) {
    const size_t from = hal.out.size();
    std::optional<armlink_Reply> r = post(seq, c);
    for (int t = 0; !r && c.which_body == armlink_Command_move_to_pose_tag && t < kMaxCheckMs;
         ++t) {
      ticks(1);
      r = reply_to(seq, from);
    }
    if (r) return *r;
    armlink_Reply none = armlink_Reply_init_zero;
    return none;
  }

  // Sends `c` with `seq` and returns at once: the reply, if it came at once (not for a
  // MoveToPose under check).
  std::optional<armlink_Reply> post(uint32_t seq, const armlink_Command& c) {
    armlink_Packet p = armlink_Packet_init_zero;
    p.seq = seq;
    p.which_body = armlink_Packet_command_tag;
    p.body.command = c;
    const size_t from = hal.out.size();
    send(p);
    return reply_to(seq, from);
  }
  // The first reply with ack == seq among the frames sent since index `from`.
  std::optional<armlink_Reply> reply_to(uint32_t seq, size_t from = 0) const {
    for (size_t i = from; i < hal.out.size(); ++i)
      if (hal.out[i].which_body == armlink_Packet_reply_tag && hal.out[i].ack == seq)
        return hal.out[i].body.reply;
    return std::nullopt;
  }
  // Takes the next sequence number (for post()).
  uint32_t next_seq() { return ++seq_; }
  static constexpr int kMaxCheckMs = 200;

  // n control ticks; with `host_alive` a heartbeat every 100 ms, as the host sends.
  void ticks(int n, bool host_alive = true) {
    for (int i = 0; i < n; ++i) {
      if (host_alive && fw_->uptime_ms() % 100 == 0) heartbeat();
      fw_->tick();
    }
  }

  // Ticks until pred(arm) holds (at most max_ms); true if it did.
  template <class Pred>
  bool run_until(Pred pred, int max_ms, bool host_alive = true) {
    for (int i = 0; i < max_ms; ++i) {
      if (pred(fw_->arm())) return true;
      ticks(1, host_alive);
    }
    return pred(fw_->arm());
  }

  armlink_Telemetry status() {
    const armlink_Reply r = command(simple(armlink_Command_get_status_tag));
    EXPECT_EQ(r.which_body, armlink_Reply_telemetry_tag);
    return r.body.telemetry;
  }

  // The newest unsolicited telemetry the firmware sent, if any.
  std::optional<armlink_Telemetry> last_telemetry() const {
    for (size_t i = hal.out.size(); i-- > 0;)
      if (hal.out[i].which_body == armlink_Packet_reply_tag && hal.out[i].ack == 0 &&
          hal.out[i].body.reply.which_body == armlink_Reply_telemetry_tag)
        return hal.out[i].body.reply.body.telemetry;
    return std::nullopt;
  }

  const armfw::Arm& arm() const { return fw_->arm(); }
  armfw::Firmware& fw() { return *fw_; }
  uint32_t seq() const { return seq_; }

  RecordingHal hal;

 private:
  std::unique_ptr<armfw::Firmware> fw_;
  uint32_t seq_ = 0;
  uint32_t session_ = 0;
};

inline bool is_ack(const armlink_Reply& r) {
  return r.which_body == armlink_Reply_ack_tag;
}
inline bool is_nack(const armlink_Reply& r, armlink_NackReason why) {
  return r.which_body == armlink_Reply_nack_tag && r.body.nack.reason == why;
}

}  // namespace sg::fwtest
