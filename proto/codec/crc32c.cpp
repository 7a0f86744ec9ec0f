#include "codec/crc32c.hpp"

namespace armlink {
namespace {

// One byte per step of the reflected polynomial 0x82F63B78: a 1 KB table in flash, built by the
// compiler. Twice as fast as the 16-entry nibble table it replaces (every reply and every
// received frame passes here, on the MCU's control tick).
struct Table {
  uint32_t v[256];
  constexpr Table() : v() {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ ((c & 1u) ? 0x82F63B78u : 0u);
      v[i] = c;
    }
  }
};
constexpr Table kTable;

}  // namespace

uint32_t crc32c(const uint8_t* data, size_t len, uint32_t crc) {
  crc = ~crc;
  for (size_t i = 0; i < len; ++i) crc = (crc >> 8) ^ kTable.v[(crc ^ data[i]) & 0xFFu];
  return ~crc;
}

}  // namespace armlink
