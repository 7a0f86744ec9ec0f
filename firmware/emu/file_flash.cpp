#include "file_flash.hpp"

#include <cstdio>
#include <cstring>

namespace armfw::emu {

FileFlash::FileFlash(std::string path) : path_(std::move(path)) {
  std::memset(mem_, 0xFF, sizeof mem_);  // erased flash
  if (path_.empty()) return;
  if (std::FILE* f = std::fopen(path_.c_str(), "rb")) {
    const size_t got = std::fread(mem_, 1, sizeof mem_, f);
    (void)got;  // a short file is a partly erased flash: the rest stays 0xFF
    std::fclose(f);
  }
}

bool FileFlash::erase(int i) {
  std::memset(mem_[i], 0xFF, kSlot);
  return flush();
}

bool FileFlash::program(int i, size_t offset, uint32_t word) {
  if (offset % 4 != 0 || offset + 4 > kSlot) return false;
  uint8_t b[4];
  std::memcpy(b, &word, 4);
  for (int k = 0; k < 4; ++k) mem_[i][offset + size_t(k)] &= b[k];  // NOR: bits only clear
  return flush();
}

bool FileFlash::flush() const {
  if (path_.empty()) return true;
  std::FILE* f = std::fopen(path_.c_str(), "wb");
  if (!f) return false;
  const bool ok = std::fwrite(mem_, 1, sizeof mem_, f) == sizeof mem_;
  return std::fclose(f) == 0 && ok;
}

}  // namespace armfw::emu
