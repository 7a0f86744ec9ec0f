#include "board/stm32f4/config_store.hpp"

#include <cstring>

#include "board/stm32f4/iwdg.hpp"
#include "board/stm32f4/registers.hpp"
#include "codec/crc32c.hpp"

extern "C" const uint8_t __config_start[];  // from the linker script

namespace armfw_board {
namespace {

// Sector erase: 1..4 s for 128 KB (RM0090 / datasheet tERASE128KB); word program: 16..100 us.
constexpr uint32_t kEraseWatchdogMs = 8000;
constexpr uint32_t kPollLimit = 40'000'000;  // register reads; far beyond a 4 s erase at 168 MHz

uint32_t header_check(const ConfigRecordHeader& h) {
  return ~(h.magic ^ (uint32_t(h.version) << 16) ^ h.length ^ h.crc);
}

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

bool erase_and_program(const ConfigRecordHeader& h, const uint8_t* blob, size_t n) {
  using namespace stm32;
  FLASH_Regs& f = *FLASH();
  if (!wait_not_busy()) return false;
  f.SR = FLASH_SR_ERRORS | FLASH_SR_EOP;  // write-1-to-clear
  f.CR = FLASH_CR_PSIZE_x32 | FLASH_CR_SER | (kConfigSector << FLASH_CR_SNB_Pos);
  f.CR |= FLASH_CR_STRT;
  if (!wait_idle()) return false;
  const uint32_t base = uint32_t(reinterpret_cast<uintptr_t>(__config_start));
  const uint32_t payload = base + sizeof(ConfigRecordHeader);
  for (size_t i = 0; i < n; i += 4) {
    uint32_t w = 0xFFFFFFFFu;
    std::memcpy(&w, blob + i, n - i < 4 ? n - i : 4);
    if (!program_word(payload + uint32_t(i), w)) return false;
  }
  uint32_t hw[4];
  std::memcpy(hw, &h, sizeof hw);
  for (int i = 3; i >= 0; --i)  // magic last: it makes the record valid
    if (!program_word(base + 4u * uint32_t(i), hw[i])) return false;
  return true;
}

}  // namespace

ConfigRecordHeader config_record_header(const uint8_t* payload, size_t n) {
  ConfigRecordHeader h{kConfigMagic, kConfigFormatVersion, uint16_t(n), armlink::crc32c(payload, n),
                       0};
  h.check = header_check(h);
  return h;
}

int config_record_check(const uint8_t* record, size_t available) {
  if (available < sizeof(ConfigRecordHeader)) return -1;
  ConfigRecordHeader h;
  std::memcpy(&h, record, sizeof h);
  if (h.magic != kConfigMagic || h.version != kConfigFormatVersion || h.check != header_check(h))
    return -1;
  if (h.length == 0 || h.length > kConfigMaxPayload || h.length > available - sizeof h) return -1;
  if (armlink::crc32c(record + sizeof h, h.length) != h.crc) return -1;
  return int(h.length);
}

ConfigBlob config_store_load() {
  const int n = config_record_check(__config_start, sizeof(ConfigRecordHeader) + kConfigMaxPayload);
  if (n < 0) return {};
  return {__config_start + sizeof(ConfigRecordHeader), size_t(n)};
}

bool config_store_save(const uint8_t* blob, size_t n) {
  using namespace stm32;
  if (blob == nullptr || n == 0 || n > kConfigMaxPayload) return false;
  const ConfigRecordHeader h = config_record_header(blob, n);
  // The CPU stalls on every flash fetch while the sector erases: give the watchdog room.
  iwdg_refresh();
  iwdg_set_timeout_ms(kEraseWatchdogMs);
  FLASH()->KEYR = FLASH_KEY1;
  FLASH()->KEYR = FLASH_KEY2;
  bool ok = erase_and_program(h, blob, n);
  FLASH()->CR = FLASH_CR_LOCK;
  // Instruction and data caches may hold the old sector contents (RM0090 §3.5.2).
  const uint32_t acr = FLASH()->ACR;
  const uint32_t off = acr & ~(FLASH_ACR_ICEN | FLASH_ACR_DCEN);
  FLASH()->ACR = off;
  FLASH()->ACR = off | FLASH_ACR_ICRST | FLASH_ACR_DCRST;  // reset only while disabled
  FLASH()->ACR = off;
  FLASH()->ACR = acr;
  iwdg_set_timeout_ms(kIwdgTimeoutMs);
  const ConfigBlob back = config_store_load();
  ok = ok && back.size == n && std::memcmp(back.data, blob, n) == 0;
  return ok;
}

}  // namespace armfw_board
