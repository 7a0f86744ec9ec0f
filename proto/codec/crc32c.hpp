// CRC-32C (Castagnoli): poly 0x1EDC6F41 (reflected 0x82F63B78), init 0xFFFFFFFF,
// reflected in and out, final xor 0xFFFFFFFF. check("123456789") == 0xE3069283.
// Nibble-table implementation: 64 bytes of table, fine for the MCU's flash and fast enough.
#pragma once
#include <cstddef>
#include <cstdint>

namespace armlink {

uint32_t crc32c(const uint8_t* data, size_t len, uint32_t crc = 0);

}  // namespace armlink
