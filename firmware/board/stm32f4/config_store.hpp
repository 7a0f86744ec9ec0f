// The persistent configuration block: flash sector 11 (0x080E0000, 128 KB; RM0090 table 5),
// outside the program image so that reflashing keeps it. Written only on an explicit command.
//
//   record = header { magic "ACFG", format version, payload length, CRC-32C of the payload }
//            + payload (the core's configuration blob), padded to a word.
// The payload is programmed first and the header last, so a write torn by a reset leaves no
// valid header: the next boot uses the defaults instead of half a configuration.
//
//   ConfigBlob b = config_store_load();   if (b.data) ... b.size bytes
//   bool ok = config_store_save(blob, n); // erase + program + read-back verify
#pragma once

#include <cstddef>
#include <cstdint>

namespace armfw_board {

constexpr uint32_t kConfigMagic = 0x47464341u;  // "ACFG" little-endian
constexpr uint16_t kConfigFormatVersion = 1;
constexpr size_t kConfigMaxPayload = 2048;
constexpr uint32_t kConfigSector = 11;

struct ConfigRecordHeader {
  uint32_t magic;
  uint16_t version;
  uint16_t length;  // payload bytes
  uint32_t crc;     // CRC-32C of the payload
  uint32_t check;   // ~(magic ^ version<<16 ^ length ^ crc): guards the header itself
};
static_assert(sizeof(ConfigRecordHeader) == 16);

// Fills a header for `payload` of n bytes.
ConfigRecordHeader config_record_header(const uint8_t* payload, size_t n);

// Checks a record in memory; returns the payload length, or -1 if the record is not valid.
int config_record_check(const uint8_t* record, size_t available);

struct ConfigBlob {
  const uint8_t* data = nullptr;  // points into flash; nullptr if there is no valid record
  size_t size = 0;
};

ConfigBlob config_store_load();

// false if n is too large, the flash reports an error, a ready-poll times out, or the
// read-back differs (e.g. under an emulator whose flash is read-only).
bool config_store_save(const uint8_t* blob, size_t n);

}  // namespace armfw_board
