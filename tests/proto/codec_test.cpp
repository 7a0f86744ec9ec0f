// The wire codec: CRC, COBS, framing, packets of every type, and a 10,000-frame corrupted
// stream in which nothing may decode as a packet that was not sent.
#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "codec/cobs.hpp"
#include "codec/crc32c.hpp"
#include "codec/frame.hpp"
#include "codec/packet.hpp"
#include "random_packets.hpp"

namespace {

using Bytes = std::vector<uint8_t>;

Bytes encode_payload(const armlink_Packet& p) {
  Bytes b(armlink::kMaxPayload);
  b.resize(armlink::packet_encode(p, b.data(), b.size()));
  return b;
}

Bytes frame_of(const Bytes& payload) {
  Bytes f(armlink::kMaxFrame);
  f.resize(armlink::frame_encode(payload.data(), payload.size(), f.data(), f.size()));
  return f;
}

std::vector<Bytes> deframe_all(const Bytes& stream) {
  armlink::Deframer d;
  std::vector<Bytes> out;
  for (uint8_t b : stream)
    if (d.push(b)) out.emplace_back(d.payload(), d.payload() + d.size());
  return out;
}

TEST(Crc32c, StandardCheckValue) {
  const uint8_t s[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(armlink::crc32c(s, sizeof s), 0xE3069283u);
  // Chaining equals one pass.
  EXPECT_EQ(armlink::crc32c(s + 4, 5, armlink::crc32c(s, 4)), 0xE3069283u);
}

TEST(Cobs, RoundTripAndNoZeros) {
  std::mt19937 rng(1);
  for (int len : {0, 1, 2, 253, 254, 255, 256, 508, 700}) {
    for (int zeros : {0, 10, 50, 100}) {
      Bytes in(len);
      for (auto& b : in) b = uint8_t(int(rng() % 100) < zeros ? 0 : 1 + rng() % 255);
      Bytes enc(armlink::cobs_max_encoded(len));
      const size_t n = armlink::cobs_encode(in.data(), in.size(), enc.data(), enc.size());
      ASSERT_GT(n, 0u);
      for (size_t i = 0; i < n; ++i) ASSERT_NE(enc[i], 0) << "len " << len;
      Bytes dec(len + 1);
      const long m = armlink::cobs_decode(enc.data(), n, dec.data(), dec.size());
      ASSERT_EQ(m, len);
      dec.resize(m);
      EXPECT_EQ(dec, in);
    }
  }
}

TEST(Cobs, RejectsInvalid) {
  uint8_t out[16];
  const uint8_t zero_inside[] = {3, 1, 0};
  EXPECT_LT(armlink::cobs_decode(zero_inside, 3, out, sizeof out), 0);
  const uint8_t past_end[] = {5, 1, 2};
  EXPECT_LT(armlink::cobs_decode(past_end, 3, out, sizeof out), 0);
}

TEST(Packet, EveryMessageTypeRoundTrips) {
  sg::test::PacketGen gen(42);
  for (int kind = 0; kind < sg::test::PacketGen::kKinds; ++kind) {
    for (int rep = 0; rep < 200; ++rep) {
      const armlink_Packet p = gen.make(kind);
      const Bytes payload = encode_payload(p);
      ASSERT_FALSE(payload.empty()) << "kind " << kind;
      const auto got = deframe_all(frame_of(payload));
      ASSERT_EQ(got.size(), 1u);
      armlink_Packet q;
      ASSERT_TRUE(armlink::packet_from_payload(got[0].data(), got[0].size(), &q));
      EXPECT_EQ(q.which_body, p.which_body);
      EXPECT_EQ(q.seq, p.seq);
      EXPECT_EQ(encode_payload(q), payload) << "kind " << kind;  // field-for-field identical
    }
  }
}

TEST(Packet, LargestPacketFitsAFrame) {
  sg::test::PacketGen gen(7);
  armlink_Packet p = gen.make(16);  // Reply with a full configuration
  p.body.reply.body.config.joints_count = 6;
  const Bytes payload = encode_payload(p);
  ASSERT_FALSE(payload.empty());
  EXPECT_LE(payload.size(), armlink::kMaxPayload);
  EXPECT_FALSE(frame_of(payload).empty());
}

// 10,000 frames; each is left intact or gets one fault: a single bit flip, truncation,
// inserted garbage, or duplication. Every decoded payload must be one that was sent, in order;
// every intact frame must be recovered.
TEST(Stream, CorruptionIsRecoveredOrRejectedNeverMisdecoded) {
  sg::test::PacketGen gen(2024);
  std::mt19937& rng = gen.rng();
  Bytes stream;
  std::vector<Bytes> sent;
  std::vector<int> fate;  // 0 intact, 1 bit flip, 2 truncated, 3 garbage, 4 duplicated
  for (int i = 0; i < 10000; ++i) {
    armlink_Packet p = gen.make(3 + int(rng() % 10));
    p.seq = uint32_t(i + 1);
    const Bytes payload = encode_payload(p);
    Bytes f = frame_of(payload);
    const int k = int(rng() % 5);
    sent.push_back(payload);
    fate.push_back(k);
    if (k == 1) {
      const size_t at = 1 + rng() % (f.size() - 2);  // inside the frame, not a delimiter
      f[at] ^= uint8_t(1u << (rng() % 8));
    } else if (k == 2) {
      f.resize(1 + rng() % (f.size() - 2));  // lose the tail (and the delimiter)
    } else if (k == 3) {
      Bytes g(1 + rng() % 40);
      for (auto& b : g) b = uint8_t(rng());
      stream.insert(stream.end(), g.begin(), g.end());
    }
    stream.insert(stream.end(), f.begin(), f.end());
    if (k == 4) stream.insert(stream.end(), f.begin(), f.end());
  }
  const auto got = deframe_all(stream);

  // Map every decoded payload back to the frame it came from (seq is unique per frame).
  size_t next = 0, intact_seen = 0;
  std::set<size_t> decoded;
  for (const Bytes& g : got) {
    armlink_Packet q;
    ASSERT_TRUE(armlink::packet_from_payload(g.data(), g.size(), &q));
    ASSERT_GE(q.seq, 1u);
    ASSERT_LE(q.seq, sent.size());
    const size_t idx = q.seq - 1;
    ASSERT_EQ(g, sent[idx]) << "frame " << idx << " decoded as something that was not sent";
    ASSERT_GE(idx + 1, next) << "out of order";
    next = idx;
    decoded.insert(idx);
  }
  for (size_t i = 0; i < sent.size(); ++i) {
    if (fate[i] == 0 || fate[i] == 3 || fate[i] == 4) {
      EXPECT_TRUE(decoded.count(i)) << "intact frame " << i << " (fate " << fate[i] << ") lost";
      ++intact_seen;
    }
    if (fate[i] == 1) {
      EXPECT_FALSE(decoded.count(i)) << "bit-flipped frame " << i << " accepted";
    }
  }
  EXPECT_GT(intact_seen, 5000u);
}

TEST(Deframer, OversizeGarbageIsDroppedAndNextFrameRecovered) {
  Bytes stream(5000, 0x55);  // no delimiter for far longer than any frame
  armlink_Packet p = sg::test::PacketGen(3).make(5);
  const Bytes payload = encode_payload(p);
  const Bytes f = frame_of(payload);
  stream.insert(stream.end(), f.begin(), f.end());
  armlink::Deframer d;
  std::vector<Bytes> got;
  for (uint8_t b : stream)
    if (d.push(b)) got.emplace_back(d.payload(), d.payload() + d.size());
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], payload);
  EXPECT_EQ(d.stats().overflows, 1u);
}

}  // namespace

namespace {
// The worked example of docs/protocol.md, byte for byte.
TEST(Frame, DocumentedHeartbeatExample) {
  armlink_Packet p = armlink_Packet_init_zero;
  p.which_body = armlink_Packet_heartbeat_tag;
  p.body.heartbeat.uptime_ms = 1;
  uint8_t f[64];
  const size_t n = armlink::packet_to_frame(p, f, sizeof f);
  const std::vector<uint8_t> want{0x00, 0x09, 0x62, 0x02, 0x08, 0x01, 0x9C, 0x31, 0x93, 0xAB, 0x00};
  EXPECT_EQ(std::vector<uint8_t>(f, f + n), want);
}
}  // namespace
