// The stored configuration: a record format and a two-slot store over any NOR-like flash, so
// that a write torn by a reset (power loss, watchdog) at any byte leaves either the old record
// or the new one readable, never a mix and never neither.
//
//   record (format 2) = header { magic "ACFG", format version, payload length, CRC-32C of the
//                       payload, generation, check word over the other five } + payload
//   format 1 (no generation; what earlier firmware wrote) is still read, as generation 0.
//
// Two slots (erase units). A save goes into the slot that does NOT hold the current record:
// erase it, program the payload, then the header from its last word to its first, the magic
// word last. Until that last word lands the slot holds no valid record and the current one is
// untouched; after it, the new record has the higher generation. A load takes the valid
// record with the highest generation (serial-number order, so the counter may wrap).
//
//   class BoardFlash : public armfw::ConfigFlash { ... };   // erase, program a word, map
//   armfw::ConfigBlob b = armfw::config_store_load(flash);  if (b.data) ... b.size bytes
//   bool ok = armfw::config_store_save(flash, blob, n);     // false: refused or flash error
//
// Portable: no registers, no heap; the board supplies the flash (firmware/board/*/config_store).
#pragma once

#include <cstddef>
#include <cstdint>

namespace armfw {

constexpr uint32_t kConfigMagic = 0x47464341u;  // "ACFG" little-endian
constexpr uint16_t kConfigFormatVersion = 2;
constexpr uint16_t kConfigFormatVersion1 = 1;  // read only
constexpr size_t kConfigMaxPayload = 2048;

struct ConfigRecordHeader {  // format 2, as stored (little-endian words)
  uint32_t magic;
  uint16_t version;
  uint16_t length;  // payload bytes
  uint32_t crc;     // CRC-32C of the payload
  uint32_t generation;
  uint32_t check;  // ~(magic ^ version<<16 ^ length ^ crc ^ generation)
};
static_assert(sizeof(ConfigRecordHeader) == 20);
constexpr size_t kConfigRecordMax = sizeof(ConfigRecordHeader) + kConfigMaxPayload;

// A header for `payload` of n bytes.
ConfigRecordHeader config_record_header(const uint8_t* payload, size_t n, uint32_t generation = 1);

struct ConfigBlob {
  const uint8_t* data = nullptr;  // the payload (in flash); nullptr: no valid record
  size_t size = 0;
  uint32_t generation = 0;
  int slot = -1;
};

// Checks a record in memory (format 1 or 2); a blob with data == nullptr if it is not valid.
ConfigBlob config_record_parse(const uint8_t* record, size_t available);

// The payload length of a valid record, or -1.
inline int config_record_check(const uint8_t* record, size_t available) {
  const ConfigBlob b = config_record_parse(record, available);
  return b.data ? int(b.size) : -1;
}

// The flash the store lives in: kSlots erase units, each memory-mapped for reading.
class ConfigFlash {
 public:
  static constexpr int kSlots = 2;
  virtual size_t slot_size() const = 0;
  virtual const uint8_t* slot(int i) const = 0;
  // Erases slot i to 0xFF. false: the flash reported an error (or timed out).
  virtual bool erase(int i) = 0;
  // Programs one little-endian word at a word-aligned offset of slot i (bits can only clear).
  virtual bool program(int i, size_t offset, uint32_t word) = 0;

 protected:
  ~ConfigFlash() = default;
};

// The newest valid record of either slot.
ConfigBlob config_store_load(const ConfigFlash& flash);

// Writes `blob` as the new record (see above). false if n is 0 or too large, the slots are too
// small or the flash reports an error. The caller reads it back with config_store_load() once
// its caches are fresh (on the STM32F4, after the flash cache reset).
bool config_store_save(ConfigFlash& flash, const uint8_t* blob, size_t n);

}  // namespace armfw
