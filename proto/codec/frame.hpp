// Frames on the wire:   0x00 | COBS( payload | CRC-32C(payload), little-endian ) | 0x00
//
// The payload is one nanopb-encoded armlink.Packet. The leading 0x00 is optional for a receiver
// (it only flushes garbage); every sender writes it. See docs/protocol.md.
#pragma once
#include <cstddef>
#include <cstdint>

#include "codec/cobs.hpp"

namespace armlink {

constexpr size_t kMaxPayload = 700;  // >= armlink_Packet_size (checked in packet.cpp)
constexpr size_t kCrcBytes = 4;
constexpr size_t kMaxFrame = 2 + cobs_max_encoded(kMaxPayload + kCrcBytes);

// Writes a complete frame for `payload` into out. Returns its length, 0 if it does not fit.
size_t frame_encode(const uint8_t* payload, size_t len, uint8_t* out, size_t cap);

// Collects bytes and hands out verified payloads. Fixed storage; any byte stream is safe input:
// garbage is skipped up to the next 0x00, oversize frames are dropped, and a frame whose COBS
// or CRC is wrong is counted and discarded.
class Deframer {
 public:
  struct Stats {
    uint32_t frames_ok = 0;
    uint32_t crc_errors = 0;
    uint32_t cobs_errors = 0;
    uint32_t overflows = 0;
    uint32_t runts = 0;  // shorter than a CRC
  };

  // Feeds one byte. Returns true when a verified payload is ready: payload()/size() are then
  // valid until the next push().
  bool push(uint8_t byte);

  const uint8_t* payload() const { return decoded_; }
  size_t size() const { return decoded_len_; }
  const Stats& stats() const { return stats_; }
  uint32_t errors() const {
    return stats_.crc_errors + stats_.cobs_errors + stats_.overflows + stats_.runts;
  }

 private:
  uint8_t raw_[kMaxFrame];
  size_t raw_len_ = 0;
  bool overflow_ = false;
  uint8_t decoded_[kMaxPayload + kCrcBytes];
  size_t decoded_len_ = 0;
  Stats stats_;
};

}  // namespace armlink
