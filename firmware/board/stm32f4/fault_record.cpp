#include "board/stm32f4/fault_record.hpp"

#include "armlink.pb.h"
#include "board/stm32f4/registers.hpp"

namespace armfw::board {

struct FaultRecord {
  uint32_t magic, kind, pc, lr, cfsr, hfsr, check;
};

}  // namespace armfw::board

// Survives a reset: the startup code neither loads nor zeroes .noinit. C linkage gives it a
// stable symbol for tools and tests: {magic 0xFA017EC0, kind, pc, lr, cfsr, hfsr, check}.
extern "C" __attribute__((section(".noinit"))) armfw::board::FaultRecord armfw_fault_record;
armfw::board::FaultRecord armfw_fault_record;

namespace armfw::board {
namespace {

constexpr uint32_t kMagic = 0xFA017EC0u;

uint32_t check_of(const FaultRecord& r) {
  return ~(r.magic ^ r.kind ^ r.pc ^ r.lr ^ r.cfsr ^ r.hfsr);
}

}  // namespace

void fault_record_store(uint32_t kind, uint32_t pc, uint32_t lr, uint32_t cfsr, uint32_t hfsr) {
  FaultRecord& rec = armfw_fault_record;
  rec = FaultRecord{kMagic, kind, pc, lr, cfsr, hfsr, 0};
  rec.check = check_of(rec);
}

LastReset take_last_reset() {
  FaultRecord& rec = armfw_fault_record;
  LastReset r;
  r.rcc_csr = stm32::RCC()->CSR;
  stm32::RCC()->CSR |= stm32::RCC_CSR_RMVF;
  const bool power_on = (r.rcc_csr & stm32::RCC_CSR_PORRSTF) != 0;
  if (!power_on && rec.magic == kMagic && rec.check == check_of(rec)) {
    r.kind = rec.kind;
    r.pc = rec.pc;
    r.lr = rec.lr;
    r.cfsr = rec.cfsr;
    r.hfsr = rec.hfsr;
    r.fault_code = armlink_FaultCode_FAULT_HARD_FAULT;
  } else if (r.rcc_csr & stm32::RCC_CSR_IWDGRSTF) {
    r.fault_code = armlink_FaultCode_FAULT_WATCHDOG_RESET;
  }
  rec = FaultRecord{};
  return r;
}

}  // namespace armfw::board
