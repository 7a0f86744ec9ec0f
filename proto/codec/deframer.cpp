#include "codec/crc32c.hpp"
#include "codec/frame.hpp"

namespace armlink {
namespace {
void put_le32(uint8_t* p, uint32_t v) {
  p[0] = uint8_t(v);
  p[1] = uint8_t(v >> 8);
  p[2] = uint8_t(v >> 16);
  p[3] = uint8_t(v >> 24);
}
uint32_t get_le32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
}  // namespace

size_t frame_encode(const uint8_t* payload, size_t len, uint8_t* out, size_t cap) {
  if (len > kMaxPayload || cap < 2 + cobs_max_encoded(len + kCrcBytes)) return 0;
  uint8_t body[kMaxPayload + kCrcBytes];
  for (size_t i = 0; i < len; ++i) body[i] = payload[i];
  put_le32(body + len, crc32c(payload, len));
  out[0] = 0;
  const size_t n = cobs_encode(body, len + kCrcBytes, out + 1, cap - 2);
  if (n == 0) return 0;
  out[1 + n] = 0;
  return n + 2;
}

bool Deframer::push(uint8_t byte) {
  if (byte != 0) {
    if (raw_len_ < sizeof raw_) {
      raw_[raw_len_++] = byte;
    } else {
      overflow_ = true;  // keep discarding until the delimiter
    }
    return false;
  }
  // Delimiter: an empty frame is just a separator.
  const size_t n = raw_len_;
  const bool overflowed = overflow_;
  raw_len_ = 0;
  overflow_ = false;
  if (overflowed) {
    ++stats_.overflows;
    return false;
  }
  if (n == 0) return false;
  const long d = cobs_decode(raw_, n, decoded_, sizeof decoded_);
  if (d < 0) {
    ++stats_.cobs_errors;
    return false;
  }
  if (size_t(d) <= kCrcBytes) {
    ++stats_.runts;
    return false;
  }
  const size_t len = size_t(d) - kCrcBytes;
  if (crc32c(decoded_, len) != get_le32(decoded_ + len)) {
    ++stats_.crc_errors;
    return false;
  }
  decoded_len_ = len;
  ++stats_.frames_ok;
  return true;
}

}  // namespace armlink
