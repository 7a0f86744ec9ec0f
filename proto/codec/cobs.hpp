// Consistent Overhead Byte Stuffing (Cheshire & Baker 1999): removes every 0x00 from a byte
// string so that 0x00 can delimit frames. Overhead: 1 byte per started 254 bytes of input.
#pragma once
#include <cstddef>
#include <cstdint>

namespace armlink {

// Worst-case encoded size of n input bytes (without the 0x00 delimiter).
constexpr size_t cobs_max_encoded(size_t n) {
  return n + n / 254 + 1;
}

// Encodes src into dst (no delimiter written). Returns the encoded length, 0 if cap is short.
size_t cobs_encode(const uint8_t* src, size_t len, uint8_t* dst, size_t cap);

// Decodes a frame body (delimiter already stripped). Returns the decoded length, or -1 when the
// input is not valid COBS (a zero byte, or a code byte pointing past the end) or cap is short.
long cobs_decode(const uint8_t* src, size_t len, uint8_t* dst, size_t cap);

}  // namespace armlink
