// STM32F405/407 peripheral registers used by this board, named as in the reference manual
// (RM0090 rev 19) and the Cortex-M4 generic user guide (PM0214). Only what the drivers touch.
//
//   stm32::RCC()->AHB1ENR |= stm32::RCC_AHB1ENR_GPIOAEN;
#pragma once

#include <cstdint>

namespace armfw::board::stm32 {

using reg32 = volatile uint32_t;

// ---- RCC (RM0090 §7.3) ----------------------------------------------------------------------
struct RCC_Regs {
  reg32 CR, PLLCFGR, CFGR, CIR, AHB1RSTR, AHB2RSTR, AHB3RSTR, RESERVED0, APB1RSTR, APB2RSTR;
  reg32 RESERVED1[2];
  reg32 AHB1ENR, AHB2ENR, AHB3ENR, RESERVED2, APB1ENR, APB2ENR;
  reg32 RESERVED3[2];
  reg32 AHB1LPENR, AHB2LPENR, AHB3LPENR, RESERVED4, APB1LPENR, APB2LPENR;
  reg32 RESERVED5[2];
  reg32 BDCR, CSR;
};
constexpr uint32_t RCC_CR_HSION = 1u << 0, RCC_CR_HSIRDY = 1u << 1;
constexpr uint32_t RCC_CR_HSEON = 1u << 16, RCC_CR_HSERDY = 1u << 17;
constexpr uint32_t RCC_CR_PLLON = 1u << 24, RCC_CR_PLLRDY = 1u << 25;
constexpr uint32_t RCC_PLLCFGR_PLLSRC_HSE = 1u << 22;
constexpr uint32_t RCC_CFGR_SW_Msk = 3u << 0, RCC_CFGR_SW_HSI = 0u, RCC_CFGR_SW_PLL = 2u;
constexpr uint32_t RCC_CFGR_SWS_Msk = 3u << 2, RCC_CFGR_SWS_PLL = 2u << 2;
constexpr uint32_t RCC_CFGR_HPRE_DIV1 = 0u << 4;
constexpr uint32_t RCC_CFGR_PPRE1_DIV4 = 5u << 10, RCC_CFGR_PPRE2_DIV2 = 4u << 13;
constexpr uint32_t RCC_AHB1ENR_GPIOAEN = 1u << 0, RCC_AHB1ENR_GPIOBEN = 1u << 1;
constexpr uint32_t RCC_AHB1ENR_GPIOCEN = 1u << 2, RCC_AHB1ENR_GPIODEN = 1u << 3;
constexpr uint32_t RCC_APB1ENR_TIM3EN = 1u << 1, RCC_APB1ENR_TIM4EN = 1u << 2;
constexpr uint32_t RCC_APB1ENR_PWREN = 1u << 28;
constexpr uint32_t RCC_APB2ENR_USART1EN = 1u << 4;
constexpr uint32_t RCC_CSR_RMVF = 1u << 24, RCC_CSR_PORRSTF = 1u << 27, RCC_CSR_SFTRSTF = 1u << 28;
constexpr uint32_t RCC_CSR_IWDGRSTF = 1u << 29, RCC_CSR_WWDGRSTF = 1u << 30;

// ---- PWR (RM0090 §5.4) ----------------------------------------------------------------------
struct PWR_Regs {
  reg32 CR, CSR;
};
constexpr uint32_t PWR_CR_VOS = 1u << 14;  // regulator scale 1 (needed for 168 MHz on the F405/407)

// ---- FLASH interface (RM0090 §3.9) ----------------------------------------------------------
struct FLASH_Regs {
  reg32 ACR, KEYR, OPTKEYR, SR, CR, OPTCR;
};
constexpr uint32_t FLASH_ACR_LATENCY_Msk = 7u, FLASH_ACR_PRFTEN = 1u << 8;
constexpr uint32_t FLASH_ACR_ICEN = 1u << 9, FLASH_ACR_DCEN = 1u << 10;
constexpr uint32_t FLASH_ACR_ICRST = 1u << 11, FLASH_ACR_DCRST = 1u << 12;
constexpr uint32_t FLASH_KEY1 = 0x45670123u, FLASH_KEY2 = 0xCDEF89ABu;
constexpr uint32_t FLASH_SR_EOP = 1u << 0, FLASH_SR_OPERR = 1u << 1, FLASH_SR_WRPERR = 1u << 4;
constexpr uint32_t FLASH_SR_PGAERR = 1u << 5, FLASH_SR_PGPERR = 1u << 6, FLASH_SR_PGSERR = 1u << 7;
constexpr uint32_t FLASH_SR_BSY = 1u << 16;
constexpr uint32_t FLASH_SR_ERRORS =
    FLASH_SR_OPERR | FLASH_SR_WRPERR | FLASH_SR_PGAERR | FLASH_SR_PGPERR | FLASH_SR_PGSERR;
constexpr uint32_t FLASH_CR_PG = 1u << 0, FLASH_CR_SER = 1u << 1, FLASH_CR_SNB_Pos = 3;
constexpr uint32_t FLASH_CR_SNB_Msk = 0xFu << 3, FLASH_CR_PSIZE_x32 = 2u << 8;
constexpr uint32_t FLASH_CR_STRT = 1u << 16, FLASH_CR_LOCK = 1u << 31;

// ---- GPIO (RM0090 §8.4) ---------------------------------------------------------------------
struct GPIO_Regs {
  reg32 MODER, OTYPER, OSPEEDR, PUPDR, IDR, ODR, BSRR, LCKR, AFR[2];
};
constexpr uint32_t GPIO_MODER_INPUT = 0u, GPIO_MODER_OUTPUT = 1u, GPIO_MODER_AF = 2u;

// ---- USART (RM0090 §30.6) -------------------------------------------------------------------
struct USART_Regs {
  reg32 SR, DR, BRR, CR1, CR2, CR3, GTPR;
};
constexpr uint32_t USART_SR_ORE = 1u << 3, USART_SR_NE = 1u << 2, USART_SR_FE = 1u << 1;
constexpr uint32_t USART_SR_RXNE = 1u << 5, USART_SR_TC = 1u << 6, USART_SR_TXE = 1u << 7;
constexpr uint32_t USART_CR1_RE = 1u << 2, USART_CR1_TE = 1u << 3, USART_CR1_RXNEIE = 1u << 5;
constexpr uint32_t USART_CR1_TXEIE = 1u << 7, USART_CR1_UE = 1u << 13;

// ---- General-purpose timers TIM2..TIM5 (RM0090 §18.4) ---------------------------------------
struct TIM_Regs {
  reg32 CR1, CR2, SMCR, DIER, SR, EGR, CCMR1, CCMR2, CCER, CNT, PSC, ARR, RCR;
  reg32 CCR[4];
  reg32 BDTR, DCR, DMAR, OR;
};
constexpr uint32_t TIM_CR1_CEN = 1u << 0, TIM_CR1_ARPE = 1u << 7, TIM_EGR_UG = 1u << 0;
constexpr uint32_t TIM_CCMR_OCxM_PWM1 = 6u << 4, TIM_CCMR_OCxPE = 1u << 3;  // for channel 1/3
constexpr uint32_t TIM_CCER_CCxE = 1u;                                      // << 4*(ch)

// ---- IWDG (RM0090 §21.4) --------------------------------------------------------------------
struct IWDG_Regs {
  reg32 KR, PR, RLR, SR;
};
constexpr uint32_t IWDG_KEY_ENABLE = 0x5555u, IWDG_KEY_RELOAD = 0xAAAAu, IWDG_KEY_START = 0xCCCCu;
constexpr uint32_t IWDG_SR_PVU = 1u << 0, IWDG_SR_RVU = 1u << 1;

// ---- Cortex-M4 core: SysTick, SCB, NVIC, FPU (PM0214 §4) ------------------------------------
struct SysTick_Regs {
  reg32 CTRL, LOAD, VAL, CALIB;
};
constexpr uint32_t SysTick_CTRL_ENABLE = 1u << 0, SysTick_CTRL_TICKINT = 1u << 1;
constexpr uint32_t SysTick_CTRL_CLKSOURCE = 1u << 2, SysTick_CTRL_COUNTFLAG = 1u << 16;

struct SCB_Regs {
  reg32 CPUID, ICSR, VTOR, AIRCR, SCR, CCR;
  reg32 SHPR[3];
  reg32 SHCSR, CFSR, HFSR, DFSR, MMFAR, BFAR, AFSR;
};
constexpr uint32_t SCB_AIRCR_VECTKEY = 0x05FAu << 16, SCB_AIRCR_SYSRESETREQ = 1u << 2;
constexpr uint32_t SCB_SHCSR_MEMFAULTENA = 1u << 16, SCB_SHCSR_BUSFAULTENA = 1u << 17;
constexpr uint32_t SCB_SHCSR_USGFAULTENA = 1u << 18;
constexpr uint32_t SCB_CCR_DIV_0_TRP = 1u << 4;

struct NVIC_Regs {
  reg32 ISER[8];
  reg32 RESERVED0[24];
  reg32 ICER[8];
  reg32 RESERVED1[24];
  reg32 ISPR[8];
  reg32 RESERVED2[24];
  reg32 ICPR[8];
  reg32 RESERVED3[24];
  reg32 IABR[8];
  reg32 RESERVED4[56];
  volatile uint8_t IP[240];
};

constexpr uint32_t kCPACR = 0xE000ED88u;  // coprocessor access control (CP10/CP11 = FPU)

// IRQ numbers (RM0090 table 61).
constexpr int USART1_IRQn = 37;

// ---- Peripheral base addresses (RM0090 table 1) ----------------------------------------------
inline RCC_Regs* RCC() {
  return reinterpret_cast<RCC_Regs*>(0x40023800u);
}
inline PWR_Regs* PWR() {
  return reinterpret_cast<PWR_Regs*>(0x40007000u);
}
inline FLASH_Regs* FLASH() {
  return reinterpret_cast<FLASH_Regs*>(0x40023C00u);
}
inline GPIO_Regs* GPIOA() {
  return reinterpret_cast<GPIO_Regs*>(0x40020000u);
}
inline GPIO_Regs* GPIOB() {
  return reinterpret_cast<GPIO_Regs*>(0x40020400u);
}
inline GPIO_Regs* GPIOC() {
  return reinterpret_cast<GPIO_Regs*>(0x40020800u);
}
inline GPIO_Regs* GPIOD() {
  return reinterpret_cast<GPIO_Regs*>(0x40020C00u);
}
inline USART_Regs* USART1() {
  return reinterpret_cast<USART_Regs*>(0x40011000u);
}
inline TIM_Regs* TIM3() {
  return reinterpret_cast<TIM_Regs*>(0x40000400u);
}
inline TIM_Regs* TIM4() {
  return reinterpret_cast<TIM_Regs*>(0x40000800u);
}
inline IWDG_Regs* IWDG() {
  return reinterpret_cast<IWDG_Regs*>(0x40003000u);
}
inline SysTick_Regs* SysTick() {
  return reinterpret_cast<SysTick_Regs*>(0xE000E010u);
}
inline SCB_Regs* SCB() {
  return reinterpret_cast<SCB_Regs*>(0xE000ED00u);
}
inline NVIC_Regs* NVIC() {
  return reinterpret_cast<NVIC_Regs*>(0xE000E100u);
}

inline void nvic_enable(int irq) {
  NVIC()->ISER[irq >> 5] = 1u << (irq & 31);
}
inline void nvic_disable(int irq) {
  NVIC()->ICER[irq >> 5] = 1u << (irq & 31);
}
inline void nvic_set_pending(int irq) {
  NVIC()->ISPR[irq >> 5] = 1u << (irq & 31);
}
inline void nvic_set_priority(int irq, uint8_t prio) {
  NVIC()->IP[irq] = uint8_t(prio << 4);
}

inline void disable_irq() {
  asm volatile("cpsid i" ::: "memory");
}
inline void enable_irq() {
  asm volatile("cpsie i" ::: "memory");
}
inline void wait_for_interrupt() {
  asm volatile("wfi" ::: "memory");
}
inline void dsb() {
  asm volatile("dsb 0xF" ::: "memory");
}
inline void isb() {
  asm volatile("isb 0xF" ::: "memory");
}

// Saves PRIMASK, masks interrupts; the destructor restores it (nesting-safe critical section).
class IrqLock {
 public:
  IrqLock() {
    asm volatile("mrs %0, primask" : "=r"(primask_));
    disable_irq();
  }
  ~IrqLock() { asm volatile("msr primask, %0" ::"r"(primask_) : "memory"); }
  IrqLock(const IrqLock&) = delete;
  IrqLock& operator=(const IrqLock&) = delete;

 private:
  uint32_t primask_;
};

}  // namespace armfw::board::stm32
