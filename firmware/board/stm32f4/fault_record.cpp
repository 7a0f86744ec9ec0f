#include "board/stm32f4/fault_record.hpp"

#include "armlink.pb.h"
#include "board/stm32f4/registers.hpp"

namespace armfw_board {
namespace {

constexpr uint32_t kMagic = 0xFA017EC0u;

struct Record {
  uint32_t magic, kind, pc, lr, cfsr, hfsr, check;
};

uint32_t check_of(const Record& r) {
  return ~(r.magic ^ r.kind ^ r.pc ^ r.lr ^ r.cfsr ^ r.hfsr);
}

// Survives a reset: the startup code neither loads nor zeroes .noinit.
__attribute__((section(".noinit"))) Record g_record;

}  // namespace

void fault_record_store(uint32_t kind, uint32_t pc, uint32_t lr, uint32_t cfsr, uint32_t hfsr) {
  g_record = Record{kMagic, kind, pc, lr, cfsr, hfsr, 0};
  g_record.check = check_of(g_record);
}

LastReset take_last_reset() {
  LastReset r;
  r.rcc_csr = stm32::RCC()->CSR;
  stm32::RCC()->CSR |= stm32::RCC_CSR_RMVF;
  const bool power_on = (r.rcc_csr & stm32::RCC_CSR_PORRSTF) != 0;
  if (!power_on && g_record.magic == kMagic && g_record.check == check_of(g_record)) {
    r.kind = g_record.kind;
    r.pc = g_record.pc;
    r.lr = g_record.lr;
    r.cfsr = g_record.cfsr;
    r.hfsr = g_record.hfsr;
    r.fault_code = armlink_FaultCode_FAULT_HARD_FAULT;
  } else if (r.rcc_csr & stm32::RCC_CSR_IWDGRSTF) {
    r.fault_code = armlink_FaultCode_FAULT_WATCHDOG_RESET;
  }
  g_record = Record{};
  return r;
}

}  // namespace armfw_board
