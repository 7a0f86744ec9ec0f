#include "codec/cobs.hpp"

namespace armlink {

size_t cobs_encode(const uint8_t* src, size_t len, uint8_t* dst, size_t cap) {
  if (cap < cobs_max_encoded(len)) return 0;
  size_t code_at = 0;  // where the current block's code byte goes
  size_t out = 1;
  uint8_t code = 1;
  for (size_t i = 0; i < len; ++i) {
    if (src[i] == 0) {
      dst[code_at] = code;
      code_at = out++;
      code = 1;
      continue;
    }
    dst[out++] = src[i];
    if (++code == 0xFF) {  // full block of 254 non-zero bytes
      dst[code_at] = code;
      code_at = out++;
      code = 1;
    }
  }
  dst[code_at] = code;
  return out;
}

long cobs_decode(const uint8_t* src, size_t len, uint8_t* dst, size_t cap) {
  size_t in = 0, out = 0;
  while (in < len) {
    const uint8_t code = src[in++];
    if (code == 0) return -1;
    if (in + code - 1 > len) return -1;
    for (uint8_t k = 1; k < code; ++k) {
      if (src[in] == 0 || out >= cap) return -1;
      dst[out++] = src[in++];
    }
    // A block shorter than 255 stands for a zero, except at the very end of the frame.
    if (code != 0xFF && in < len) {
      if (out >= cap) return -1;
      dst[out++] = 0;
    }
  }
  return static_cast<long>(out);
}

}  // namespace armlink
