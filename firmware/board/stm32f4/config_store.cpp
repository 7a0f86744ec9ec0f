#include "board/stm32f4/config_store.hpp"

#include <cstring>

#include "board/stm32f4/iwdg.hpp"
#include "board/stm32f4/registers.hpp"

extern "C" const uint8_t __config_start[];  // from the linker script

namespace armfw::board {
namespace {

// Sector erase: 1..4 s for 128 KB (RM0090 / datasheet tERASE128KB); word program: 16..100 us.
constexpr uint32_t kEraseWatchdogMs = 8000;
constexpr uint32_t kPollLimit = 40'000'000;  // register reads; far beyond a 4 s erase at 168 MHz

bool wait_not_busy() {
  for (uint32_t i = 0; i < kPollLimit; ++i)
    if ((stm32::FLASH()->SR & stm32::FLASH_SR_BSY) == 0) return true;
  return false;
}

bool wait_idle() {
  return wait_not_busy() && (stm32::FLASH()->SR & stm32::FLASH_SR_ERRORS) == 0;
}

bool program_word(uint32_t addr, uint32_t value) {
  stm32::FLASH()->CR = stm32::FLASH_CR_PSIZE_x32 | stm32::FLASH_CR_PG;
  *reinterpret_cast<volatile uint32_t*>(addr) = value;
  stm32::dsb();
  return wait_idle();
}

// Sectors 10 and 11 as the core's two slots, programmed word by word through the registers.
class SectorFlash final : public armfw::ConfigFlash {
 public:
  size_t slot_size() const override { return kConfigSlotBytes; }
  const uint8_t* slot(int i) const override {
    return __config_start + size_t(i) * kConfigSlotBytes;
  }
  bool erase(int i) override {
    using namespace armfw::board::stm32;
    FLASH_Regs& f = *FLASH();
    if (!wait_not_busy()) return false;
    f.SR = FLASH_SR_ERRORS | FLASH_SR_EOP;  // write-1-to-clear
    f.CR = FLASH_CR_PSIZE_x32 | FLASH_CR_SER | ((kConfigSectorA + uint32_t(i)) << FLASH_CR_SNB_Pos);
    f.CR |= FLASH_CR_STRT;
    return wait_idle();
  }
  bool program(int i, size_t offset, uint32_t word) override {
    return program_word(uint32_t(reinterpret_cast<uintptr_t>(slot(i))) + uint32_t(offset), word);
  }
};

}  // namespace

ConfigBlob config_store_load() {
  SectorFlash flash;
  return armfw::config_store_load(flash);
}

bool config_store_save(const uint8_t* blob, size_t n) {
  using namespace armfw::board::stm32;
  if (blob == nullptr || n == 0 || n > kConfigMaxPayload) return false;
  // The CPU stalls on every flash fetch while the sector erases: give the watchdog room.
  iwdg_refresh();
  iwdg_set_timeout_ms(kEraseWatchdogMs);
  FLASH()->KEYR = FLASH_KEY1;
  FLASH()->KEYR = FLASH_KEY2;
  SectorFlash flash;
  bool ok = armfw::config_store_save(flash, blob, n);
  FLASH()->CR = FLASH_CR_LOCK;
  // Instruction and data caches may hold the old sector contents (RM0090 §3.5.2).
  const uint32_t acr = FLASH()->ACR;
  const uint32_t off = acr & ~(FLASH_ACR_ICEN | FLASH_ACR_DCEN);
  FLASH()->ACR = off;
  FLASH()->ACR = off | FLASH_ACR_ICRST | FLASH_ACR_DCRST;  // reset only while disabled
  FLASH()->ACR = off;
  FLASH()->ACR = acr;
  iwdg_set_timeout_ms(kIwdgTimeoutMs);
  // Read back now that the caches are fresh: the newest record must be this one.
  const ConfigBlob back = config_store_load();
  return ok && back.size == n && std::memcmp(back.data, blob, n) == 0;
}

}  // namespace armfw::board
