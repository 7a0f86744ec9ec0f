// Reset, the vector table and the fault handlers (PM0214 §2.3, RM0090 §12 table 61).
//
// Reset order: FPU on (before any float instruction can run), .data copied from flash, .bss
// zeroed, static constructors, main(). A fault or an unexpected interrupt freezes every output
// in its last complete state (the servos hold, like an e-stop), records what happened in
// no-init RAM for the next boot to report, and resets the MCU.
#include <cstdint>

#include "board/stm32f4/fault_record.hpp"
#include "board/stm32f4/pwm.hpp"
#include "board/stm32f4/registers.hpp"

extern "C" {
extern uint32_t __stack_top, __data_start, __data_end, __data_load, __bss_start, __bss_end;
using InitFn = void (*)();
extern InitFn __init_array_start[], __init_array_end[];

int main();
void Reset_Handler();
void reset_continue();
void fault_entry(const uint32_t* frame, uint32_t kind);
void Default_Handler();
void HardFault_Handler();
void MemManage_Handler();
void BusFault_Handler();
void UsageFault_Handler();
void NMI_Handler() __attribute__((weak, nothrow, alias("Default_Handler")));
void SVC_Handler() __attribute__((weak, nothrow, alias("Default_Handler")));
void DebugMon_Handler() __attribute__((weak, nothrow, alias("Default_Handler")));
void PendSV_Handler() __attribute__((weak, nothrow, alias("Default_Handler")));
void SysTick_Handler() __attribute__((weak, nothrow, alias("Default_Handler")));
void USART1_IRQHandler() __attribute__((weak, nothrow, alias("Default_Handler")));

// A pure virtual call can only come from a corrupted object: treat it as a fault.
void __cxa_pure_virtual() {
  fault_entry(nullptr, armfw::board::kFaultKindPureVirtual);
}
}

namespace {
using Handler = void (*)();
constexpr int kIrqCount = 82;  // STM32F405/407: IRQ 0 (WWDG) .. 81 (FPU)
}  // namespace

extern "C" __attribute__((section(".isr_vector"), used))
const Handler g_vector_table[16 + kIrqCount] = {
    reinterpret_cast<Handler>(&__stack_top),
    Reset_Handler,
    NMI_Handler,
    HardFault_Handler,
    MemManage_Handler,
    BusFault_Handler,
    UsageFault_Handler,
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    SVC_Handler,
    DebugMon_Handler,
    nullptr,
    PendSV_Handler,
    SysTick_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,  // IRQ 0..5
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,  // IRQ 6..11
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,  // IRQ 12..17
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,  // IRQ 18..23
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,  // IRQ 24..29
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,  // IRQ 30..35
    Default_Handler,
    USART1_IRQHandler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,  // IRQ 36..41
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,  // IRQ 42..47
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,  // IRQ 48..53
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,  // IRQ 54..59
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,  // IRQ 60..65
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,  // IRQ 66..71
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,  // IRQ 72..77
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,  // IRQ 78..81
};

// Runs before anything else: grant CP10/CP11 full access (the FPU), then continue in C++.
extern "C" __attribute__((naked, noreturn)) void Reset_Handler() {
  asm volatile(
      "ldr r0, =0xE000ED88\n"
      "ldr r1, [r0]\n"
      "orr r1, r1, #(0xF << 20)\n"
      "str r1, [r0]\n"
      "dsb\n"
      "isb\n"
      "b reset_continue\n");
}

extern "C" __attribute__((noreturn, used)) void reset_continue() {
  using namespace armfw::board;  // stm32:: registers
  for (uint32_t *src = &__data_load, *dst = &__data_start; dst < &__data_end;) *dst++ = *src++;
  for (uint32_t* dst = &__bss_start; dst < &__bss_end;) *dst++ = 0;
  for (InitFn* f = __init_array_start; f < __init_array_end; ++f) (*f)();
  // Interrupts use this table even when a bootloader started us with its own in VTOR.
  stm32::SCB()->VTOR = uint32_t(reinterpret_cast<uintptr_t>(g_vector_table));
  // Memory, bus and usage faults get their own handlers; divide by zero traps.
  stm32::SCB()->SHCSR |=
      stm32::SCB_SHCSR_MEMFAULTENA | stm32::SCB_SHCSR_BUSFAULTENA | stm32::SCB_SHCSR_USGFAULTENA;
  stm32::SCB()->CCR |= stm32::SCB_CCR_DIV_0_TRP;
  main();
  fault_entry(nullptr, armfw::board::kFaultKindMainReturned);
}

// Each fault handler passes the stacked exception frame (MSP or PSP, per EXC_RETURN bit 2).
#define ARMFW_FAULT_HANDLER(name, kind)           \
  extern "C" __attribute__((naked)) void name() { \
    asm volatile(                                 \
        "tst lr, #4\n"                            \
        "ite eq\n"                                \
        "mrseq r0, msp\n"                         \
        "mrsne r0, psp\n"                         \
        "mov r1, %0\n"                            \
        "b fault_entry\n" ::"i"(kind));           \
  }
ARMFW_FAULT_HANDLER(HardFault_Handler, armfw::board::kFaultKindHard)
ARMFW_FAULT_HANDLER(MemManage_Handler, armfw::board::kFaultKindMemManage)
ARMFW_FAULT_HANDLER(BusFault_Handler, armfw::board::kFaultKindBus)
ARMFW_FAULT_HANDLER(UsageFault_Handler, armfw::board::kFaultKindUsage)
ARMFW_FAULT_HANDLER(Default_Handler, armfw::board::kFaultKindUnexpectedIrq)
#undef ARMFW_FAULT_HANDLER

extern "C" __attribute__((noreturn, used)) void fault_entry(const uint32_t* frame, uint32_t kind) {
  using namespace armfw::board;  // stm32:: registers
  stm32::disable_irq();
  armfw::board::pwm_freeze();  // hold the last complete set of pulse widths
  uint32_t pc = 0, lr = 0;
  if (frame != nullptr) {
    lr = frame[5];
    pc = frame[6];
  }
  armfw::board::fault_record_store(kind, pc, lr, stm32::SCB()->CFSR, stm32::SCB()->HFSR);
  stm32::dsb();
  stm32::SCB()->AIRCR = stm32::SCB_AIRCR_VECTKEY | stm32::SCB_AIRCR_SYSRESETREQ;
  stm32::dsb();
  for (;;) {
  }
}
