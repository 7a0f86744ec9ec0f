#include "codec/crc32c.hpp"

namespace armlink {
namespace {
// Table for one 4-bit step of the reflected polynomial 0x82F63B78.
constexpr uint32_t kNibble[16] = {
    0x00000000, 0x105EC76F, 0x20BD8EDE, 0x30E349B1, 0x417B1DBC, 0x5125DAD3, 0x61C69362, 0x7198540D,
    0x82F63B78, 0x92A8FC17, 0xA24BB5A6, 0xB21572C9, 0xC38D26C4, 0xD3D3E1AB, 0xE330A81A, 0xF36E6F75};
}  // namespace

uint32_t crc32c(const uint8_t* data, size_t len, uint32_t crc) {
  crc = ~crc;
  for (size_t i = 0; i < len; ++i) {
    crc ^= data[i];
    crc = (crc >> 4) ^ kNibble[crc & 0xF];
    crc = (crc >> 4) ^ kNibble[crc & 0xF];
  }
  return ~crc;
}

}  // namespace armlink
