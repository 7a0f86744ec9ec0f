// Randomised fuzzing (bounded in time; SG_FUZZ_SECONDS, default 15) of the frame decoder, the
// message decoder and the whole firmware input path: random bytes, and valid frames mutated
// by bit flips, byte changes, splices and truncations. Run under ASan/UBSan in CI, where any
// out-of-bounds access or undefined behaviour fails the test. Invariants checked here: the
// firmware's commanded joints stay finite and inside their limits, and no frame that fails
// its CRC is ever decoded.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "codec/frame.hpp"
#include "codec/packet.hpp"
#include "core/firmware.hpp"
#include "random_packets.hpp"

namespace {

using Bytes = std::vector<uint8_t>;

class NullHal final : public armfw::Hal {
 public:
  size_t serial_write(const uint8_t*, size_t n) override {
    bytes_out += n;
    return n;
  }
  void set_servo_pulses(const float us[armfw::kServoChannels]) override {
    for (int i = 0; i < armfw::kServoChannels; ++i) last[i] = us[i];
  }
  size_t bytes_out = 0;
  float last[armfw::kServoChannels] = {};
};

double budget_s() {
  const char* e = std::getenv("SG_FUZZ_SECONDS");
  return e ? std::atof(e) : 15.0;
}

// An independent receiver written from docs/protocol.md §2 (bitwise CRC-32C, plain COBS), fed
// the same bytes as the Deframer: the payloads it accepts are the only ones the Deframer may
// hand out, in the same order. Counts the frames it refuses for their CRC.
class ReferenceReceiver {
 public:
  // Returns true when `b` completes a frame that passes every check; payload() is then valid.
  bool push(uint8_t b) {
    if (b != 0) {
      raw_.push_back(b);
      return false;
    }
    Bytes raw;
    raw.swap(raw_);
    if (raw.empty() || raw.size() > armlink::kMaxFrame) return false;
    Bytes dec;
    for (size_t i = 0; i < raw.size();) {
      const size_t code = raw[i++];
      if (code == 0 || i + code - 1 > raw.size()) return false;
      for (size_t k = 1; k < code; ++k) dec.push_back(raw[i++]);
      if (code != 0xFF && i < raw.size()) dec.push_back(0);
    }
    if (dec.size() > armlink::kMaxPayload + armlink::kCrcBytes || dec.size() <= 4) return false;
    const size_t n = dec.size() - 4;
    uint32_t crc = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; ++i) {
      crc ^= dec[i];
      for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (crc & 1 ? 0x82F63B78u : 0u);
    }
    crc = ~crc;
    const uint32_t stored = uint32_t(dec[n]) | uint32_t(dec[n + 1]) << 8 |
                            uint32_t(dec[n + 2]) << 16 | uint32_t(dec[n + 3]) << 24;
    if (crc != stored) {
      ++crc_rejects;
      return false;
    }
    dec.resize(n);
    payload_.swap(dec);
    return true;
  }
  const Bytes& payload() const { return payload_; }
  uint64_t crc_rejects = 0;

 private:
  Bytes raw_, payload_;
};

Bytes mutate(Bytes f, std::mt19937& rng) {
  switch (rng() % 5) {
    case 0:
      if (!f.empty()) f[rng() % f.size()] ^= uint8_t(1u << (rng() % 8));
      break;
    case 1:
      if (!f.empty()) f[rng() % f.size()] = uint8_t(rng());
      break;
    case 2:
      if (f.size() > 2) f.resize(rng() % f.size());
      break;
    case 3: {
      const size_t at = f.empty() ? 0 : rng() % f.size();
      Bytes g(rng() % 16);
      for (auto& b : g) b = uint8_t(rng());
      f.insert(f.begin() + long(at), g.begin(), g.end());
      break;
    }
    default:
      break;  // unchanged
  }
  return f;
}

TEST(Fuzz, FrameAndMessageDecoders) {
  sg::test::PacketGen gen(99);
  std::mt19937& rng = gen.rng();
  armlink::Deframer d;
  ReferenceReceiver ref;
  uint64_t ref_frames = 0, crc_failed_seen = 0;
  const auto t_end =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(budget_s() / 2);
  uint64_t inputs = 0, decoded = 0;
  uint8_t frame[armlink::kMaxFrame];
  while (std::chrono::steady_clock::now() < t_end) {
    for (int i = 0; i < 200; ++i, ++inputs) {
      Bytes in;
      if (rng() % 4 == 0) {
        in.resize(rng() % 900);
        for (auto& b : in) b = uint8_t(rng() % 3 == 0 ? 0 : rng());
      } else {
        const armlink_Packet p = gen.make(int(rng() % sg::test::PacketGen::kKinds));
        const size_t n = armlink::packet_to_frame(p, frame, sizeof frame);
        in = mutate(Bytes(frame, frame + n), rng);
      }
      for (uint8_t b : in) {
        const uint32_t crc_before = d.stats().crc_errors;
        const bool got = d.push(b);
        const bool want = ref.push(b);
        if (d.stats().crc_errors != crc_before) ++crc_failed_seen;
        // No frame that fails its CRC (or its framing) is ever decoded, and every good one is.
        ASSERT_EQ(got, want) << "input " << inputs << ": the deframer "
                             << (got ? "accepted a frame the reference refused"
                                     : "refused a frame that passes every check");
        if (!got) continue;
        ++ref_frames;
        ASSERT_EQ(Bytes(d.payload(), d.payload() + d.size()), ref.payload())
            << "input " << inputs << ": the payload differs from the frame's";
        armlink_Packet q;
        if (armlink::packet_from_payload(d.payload(), d.size(), &q)) ++decoded;
      }
      // Raw payload decoding without framing: nanopb must reject or accept, never overrun.
      armlink_Packet q;
      armlink::packet_from_payload(in.data(), in.size(), &q);
    }
  }
  EXPECT_GT(inputs, 1000u);
  EXPECT_GT(decoded, 0u);  // the unmutated share must get through
  // The run fed frames that fail their CRC, and the deframer counted each one the reference did.
  EXPECT_GT(ref.crc_rejects, 100u);
  EXPECT_EQ(crc_failed_seen, ref.crc_rejects);
  EXPECT_EQ(d.stats().frames_ok, ref_frames);
  RecordProperty("inputs", std::to_string(inputs));
}

TEST(Fuzz, FirmwareInputPath) {
  sg::test::PacketGen gen(7);
  std::mt19937& rng = gen.rng();
  NullHal hal;
  static armfw::Firmware fw(hal);
  fw.boot(nullptr, 0);
  uint8_t frame[armlink::kMaxFrame];
  // Open a session so commands are executed, not just refused.
  armlink_Packet hello = armlink_Packet_init_zero;
  hello.which_body = armlink_Packet_hello_tag;
  hello.body.hello.protocol_version = armlink_ProtocolVersion_PROTOCOL_VERSION_CURRENT;
  hello.body.hello.session_id = 1234;
  size_t n = armlink::packet_to_frame(hello, frame, sizeof frame);
  fw.on_rx(frame, n);

  const auto t_end =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(budget_s() / 2);
  uint32_t seq = 1;
  uint64_t inputs = 0;
  while (std::chrono::steady_clock::now() < t_end) {
    for (int i = 0; i < 100; ++i, ++inputs) {
      armlink_Packet p = gen.make(int(rng() % sg::test::PacketGen::kKinds));
      if (p.which_body == armlink_Packet_command_tag) p.seq = seq++;
      n = armlink::packet_to_frame(p, frame, sizeof frame);
      const Bytes in = mutate(Bytes(frame, frame + n), rng);
      fw.on_rx(in.data(), in.size());
      fw.tick();
      const armfw::ArmConfig& cfg = fw.arm().config();
      for (int j = 0; j < cfg.joint_count; ++j) {
        const float q = fw.arm().q_cmd()[j];
        ASSERT_TRUE(std::isfinite(q));
        ASSERT_GE(q, cfg.joints[j].q_min - 1e-3f);
        ASSERT_LE(q, cfg.joints[j].q_max + 1e-3f);
      }
    }
  }
  EXPECT_GT(inputs, 1000u);
  EXPECT_GT(hal.bytes_out, 0u);
}

}  // namespace

namespace {
// While no host is connected the READY banner repeats once a second, not once a tick.
TEST(Firmware, ReadyBannerOncePerSecondWhileDisconnected) {
  class CountingHal final : public armfw::Hal {
   public:
    size_t serial_write(const uint8_t* d, size_t n) override {
      for (size_t i = 0; i < n; ++i)
        if (deframer.push(d[i])) ++frames;
      return n;
    }
    void set_servo_pulses(const float*) override {}
    armlink::Deframer deframer;
    int frames = 0;
  } hal;
  static armfw::Firmware fw(hal);
  fw.boot(nullptr, 0);
  for (int i = 0; i < 5000; ++i) fw.tick();
  EXPECT_GE(hal.frames, 5);
  EXPECT_LE(hal.frames, 7);
}
}  // namespace
