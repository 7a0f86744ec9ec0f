// The reply fast path of packet_encode (one pass over the reply's member instead of nanopb's
// nested sizing passes) writes exactly the bytes pb_encode writes, for every reply kind.
#include <gtest/gtest.h>
#include <pb_encode.h>

#include <cmath>
#include <random>
#include <vector>

#include "codec/packet.hpp"
#include "core/config_wire.hpp"

namespace {

std::vector<uint8_t> reference(const armlink_Packet& p) {
  std::vector<uint8_t> b(armlink::kMaxPayload);
  pb_ostream_t os = pb_ostream_from_buffer(b.data(), b.size());
  EXPECT_TRUE(pb_encode(&os, armlink_Packet_fields, &p));
  b.resize(os.bytes_written);
  return b;
}

std::vector<uint8_t> fast(const armlink_Packet& p) {
  std::vector<uint8_t> b(armlink::kMaxPayload);
  b.resize(armlink::packet_encode(p, b.data(), b.size()));
  return b;
}

TEST(PacketEncode, ReplyFastPathMatchesNanopb) {
  std::mt19937 rng(5);
  for (int k = 0; k < 2000; ++k) {
    armlink_Packet p = armlink_Packet_init_zero;
    p.which_body = armlink_Packet_reply_tag;
    p.seq = k % 3 == 0 ? 0 : uint32_t(rng()) >> (rng() % 32);
    p.ack = k % 4 == 0 ? 0 : uint32_t(rng()) >> (rng() % 32);
    armlink_Reply& r = p.body.reply;
    switch (k % 5) {
      case 0:
        r.which_body = armlink_Reply_ack_tag;
        r.body.ack.seq = k % 2 ? 0 : uint32_t(rng());
        break;
      case 1:
        r.which_body = armlink_Reply_nack_tag;
        r.body.nack.seq = uint32_t(rng());
        r.body.nack.reason = armlink_NackReason(rng() % 15);
        std::snprintf(r.body.nack.detail, sizeof r.body.nack.detail, "detail %d", k);
        break;
      case 2:
      case 3: {
        r.which_body = armlink_Reply_telemetry_tag;
        armlink_Telemetry& t = r.body.telemetry;
        t.uptime_ms = uint32_t(rng());
        t.state = armlink_ArmState(rng() % 7);
        t.q_count = t.qd_count = t.q_cmd_count = pb_size_t(k % 7);
        for (int i = 0; i < 6; ++i)
          t.q[i] = t.qd[i] = t.q_cmd[i] = float(int(rng() % 2000) - 1000) / 7;
        t.has_tcp = k % 2 == 0;
        t.tcp.position = {0.1f, -0.2f, float(k)};
        t.tcp.orientation = {1, 0, 0, 0};
        t.executed = uint32_t(rng());
        t.command_digest = uint32_t(rng());
        t.rx_overruns = k % 3 ? 0 : uint32_t(rng());
        t.checking_seq = k % 4 ? 0 : uint32_t(rng()) >> (rng() % 32);
        t.gripper_closed = k % 3 == 1;
        t.fault = armlink_FaultCode(rng() % 7);
        t.phase = armlink_MotionPhase(rng() % 10);
        t.last_seq = k % 2 ? 0 : uint32_t(rng());
        t.rx_errors = uint32_t(rng() % 300);
        const float special[] = {0.0f, -0.0f, std::nanf(""), 1e-40f, -3.5f, 0.25f};
        t.motion_remaining_s = special[rng() % 6];
        t.tcp.position.y = special[rng() % 6];
        t.tcp.orientation.x = special[rng() % 6];
        t.tcp.has_position = k % 5 != 2;
        t.tcp.has_orientation = k % 7 != 3;
        if (k % 11 == 0) t.q[0] = -0.0f;
        break;
      }
      default:
        r.which_body = armlink_Reply_config_tag;
        armfw::config_to_wire(armfw::default_arm_config(), &r.body.config);
        r.body.config.heartbeat_timeout_ms = uint32_t(rng() % 20000);
        break;
    }
    const auto want = reference(p), got = fast(p);
    ASSERT_FALSE(want.empty());
    ASSERT_EQ(got, want) << "packet " << k << " (reply kind " << r.which_body << ")";
    armlink_Packet back;
    ASSERT_TRUE(armlink::packet_from_payload(got.data(), got.size(), &back));
    EXPECT_EQ(back.seq, p.seq);
    EXPECT_EQ(back.body.reply.which_body, r.which_body);
  }
}

TEST(PacketEncode, TooSmallABufferIsRefused) {
  armlink_Packet p = armlink_Packet_init_zero;
  p.which_body = armlink_Packet_reply_tag;
  p.body.reply.which_body = armlink_Reply_config_tag;
  armfw::config_to_wire(armfw::default_arm_config(), &p.body.reply.body.config);
  uint8_t small[64];
  EXPECT_EQ(armlink::packet_encode(p, small, sizeof small), 0u);
}

}  // namespace
