// The emulator's configuration flash: the core's two-slot store (core/config_record.hpp) over
// two 4 KB slots held in memory and, with a path, mirrored to a file after every erase and
// program, so a persisted configuration survives a restart of armfw-emu as it survives a reset
// of the board. A file that cannot be written makes the write fail (the host sees NACK_FLASH).
//
//   FileFlash flash("/tmp/armfw-config.bin");   // "" = memory only
//   config_store_save(flash, blob, n);  config_store_load(flash);
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/config_record.hpp"

namespace armfw::emu {

class FileFlash final : public armfw::ConfigFlash {
 public:
  static constexpr size_t kSlot = 4096;  // >= header + largest configuration

  explicit FileFlash(std::string path);

  size_t slot_size() const override { return kSlot; }
  const uint8_t* slot(int i) const override { return mem_[i]; }
  bool erase(int i) override;
  bool program(int i, size_t offset, uint32_t word) override;

 private:
  bool flush() const;

  std::string path_;
  uint8_t mem_[kSlots][kSlot];
};

}  // namespace armfw::emu
