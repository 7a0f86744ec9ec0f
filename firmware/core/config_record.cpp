#include "core/config_record.hpp"

#include <cstring>

#include "codec/crc32c.hpp"

namespace armfw {
namespace {

uint32_t get32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

uint32_t check_word(uint32_t magic, uint32_t version, uint32_t length, uint32_t crc,
                    uint32_t generation) {
  return ~(magic ^ (version << 16) ^ length ^ crc ^ generation);
}

// a is newer than b in serial-number order (the generation counter may wrap).
bool newer(uint32_t a, uint32_t b) {
  return int32_t(a - b) > 0;
}

}  // namespace

ConfigRecordHeader config_record_header(const uint8_t* payload, size_t n, uint32_t generation) {
  ConfigRecordHeader h{
      kConfigMagic, kConfigFormatVersion, uint16_t(n), armlink::crc32c(payload, n), generation, 0};
  h.check = check_word(h.magic, h.version, h.length, h.crc, h.generation);
  return h;
}

ConfigBlob config_record_parse(const uint8_t* r, size_t available) {
  if (available < 16 || get32(r) != kConfigMagic) return {};
  const uint32_t vl = get32(r + 4), version = vl & 0xFFFFu, length = vl >> 16;
  const uint32_t crc = get32(r + 8);
  uint32_t generation = 0;
  size_t header = 0;
  if (version == kConfigFormatVersion1) {
    // Format 1: {magic, version | length << 16, crc, check}, check without a generation.
    if (get32(r + 12) != check_word(kConfigMagic, version, length, crc, 0)) return {};
    header = 16;
  } else if (version == kConfigFormatVersion) {
    if (available < sizeof(ConfigRecordHeader)) return {};
    generation = get32(r + 12);
    if (get32(r + 16) != check_word(kConfigMagic, version, length, crc, generation)) return {};
    header = sizeof(ConfigRecordHeader);
  } else {
    return {};
  }
  if (length == 0 || length > kConfigMaxPayload || length > available - header) return {};
  if (armlink::crc32c(r + header, length) != crc) return {};
  ConfigBlob b;
  b.data = r + header;
  b.size = length;
  b.generation = generation;
  return b;
}

ConfigBlob config_store_load(const ConfigFlash& flash) {
  ConfigBlob best;
  for (int i = 0; i < ConfigFlash::kSlots; ++i) {
    ConfigBlob b = config_record_parse(flash.slot(i), flash.slot_size());
    if (!b.data) continue;
    b.slot = i;
    if (!best.data || newer(b.generation, best.generation)) best = b;
  }
  return best;
}

bool config_store_save(ConfigFlash& flash, const uint8_t* blob, size_t n) {
  if (blob == nullptr || n == 0 || n > kConfigMaxPayload) return false;
  if (flash.slot_size() < sizeof(ConfigRecordHeader) + ((n + 3) & ~size_t(3))) return false;
  const ConfigBlob cur = config_store_load(flash);
  // Never the slot that holds the current record: it must survive until the new one is whole.
  const int target = cur.data ? (cur.slot + 1) % ConfigFlash::kSlots : 0;
  const ConfigRecordHeader h = config_record_header(blob, n, cur.data ? cur.generation + 1 : 1);
  if (!flash.erase(target)) return false;
  for (size_t i = 0; i < n; i += 4) {
    uint32_t w = 0xFFFFFFFFu;
    std::memcpy(&w, blob + i, n - i < 4 ? n - i : 4);
    if (!flash.program(target, sizeof h + i, w)) return false;
  }
  uint32_t hw[sizeof h / 4];
  std::memcpy(hw, &h, sizeof h);
  for (int i = int(sizeof h / 4) - 1; i >= 0; --i)  // the magic word last: it makes it valid
    if (!flash.program(target, 4u * size_t(i), hw[i])) return false;
  return true;
}

}  // namespace armfw
