// The persistent configuration on the STM32F4: flash sectors 10 and 11 (0x080C0000 and
// 0x080E0000, 128 KB each; RM0090 table 5), outside the program image so that reflashing keeps
// them. Two slots of the core's store (core/config_record.hpp): a write torn by a reset leaves
// the old or the new configuration, never a mix. Written only on an explicit command.
//
//   ConfigBlob b = config_store_load();   if (b.data) ... b.size bytes
//   bool ok = config_store_save(blob, n); // erase + program + read-back verify
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/config_record.hpp"

namespace armfw::board {

using armfw::config_record_check;
using armfw::config_record_header;
using armfw::ConfigBlob;
using armfw::ConfigRecordHeader;
using armfw::kConfigFormatVersion;
using armfw::kConfigMagic;
using armfw::kConfigMaxPayload;

constexpr uint32_t kConfigSectorA = 10;  // slot 0; slot 1 is the next sector
constexpr uint32_t kConfigSlotBytes = 128 * 1024;

ConfigBlob config_store_load();

// false if n is too large, the flash reports an error, a ready-poll times out, or the
// read-back differs (e.g. under an emulator whose flash is read-only).
bool config_store_save(const uint8_t* blob, size_t n);

}  // namespace armfw::board
