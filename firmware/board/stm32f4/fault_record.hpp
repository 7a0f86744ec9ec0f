// What went wrong before the last reset, carried across the reset in no-init RAM.
//
//   fault_record_store(kind, pc, lr, cfsr, hfsr);   // from a fault handler, then reset
//   LastReset r = take_last_reset();                // at boot: read once, then cleared
//   r.fault_code                                    // armlink FaultCode for the READY banner
#pragma once

#include <cstdint>

namespace armfw::board {

constexpr uint32_t kFaultKindNone = 0;
constexpr uint32_t kFaultKindHard = 1;
constexpr uint32_t kFaultKindMemManage = 2;
constexpr uint32_t kFaultKindBus = 3;
constexpr uint32_t kFaultKindUsage = 4;
constexpr uint32_t kFaultKindUnexpectedIrq = 5;
constexpr uint32_t kFaultKindPureVirtual = 6;
constexpr uint32_t kFaultKindMainReturned = 7;

struct LastReset {
  uint32_t fault_code = 0;  // armlink FaultCode: 0, FAULT_HARD_FAULT or FAULT_WATCHDOG_RESET
  uint32_t kind = kFaultKindNone;
  uint32_t pc = 0, lr = 0, cfsr = 0, hfsr = 0;
  uint32_t rcc_csr = 0;  // reset flags as read at boot
};

// Called with interrupts masked, immediately before the reset.
void fault_record_store(uint32_t kind, uint32_t pc, uint32_t lr, uint32_t cfsr, uint32_t hfsr);

// Reads and clears the record and the RCC reset flags. A CPU fault wins over an IWDG reset.
LastReset take_last_reset();

}  // namespace armfw::board
