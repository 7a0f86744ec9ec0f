#include "board/stm32f4/clock.hpp"

#include "board/stm32f4/registers.hpp"

namespace armfw::board {
namespace {

// Polls at most ~kPollLimit register reads (a few ms at 16 MHz; HSE start-up is < 2 ms).
constexpr uint32_t kPollLimit = 50'000;

bool wait_set(stm32::reg32& reg, uint32_t mask, uint32_t value) {
  for (uint32_t i = 0; i < kPollLimit; ++i)
    if ((reg & mask) == value) return true;
  return false;
}

Clocks nominal(ClockSource source) {
  Clocks c;
  c.sysclk_hz = kSysclkHz;
  c.apb1_hz = kSysclkHz / 4;
  c.apb1_timer_hz = kSysclkHz / 2;
  c.apb2_hz = kSysclkHz / 2;
  c.source = source;
  return c;
}

}  // namespace

Clocks clock_init() {
  using namespace armfw::board::stm32;
  RCC_Regs& rcc = *RCC();
  rcc.CR |= RCC_CR_HSION;
  const bool rcc_modelled = wait_set(rcc.CR, RCC_CR_HSIRDY, RCC_CR_HSIRDY);

  // Regulator scale 1 and 5 flash wait states (3.3 V, 150..168 MHz; RM0090 table 10).
  rcc.APB1ENR |= RCC_APB1ENR_PWREN;
  PWR()->CR |= PWR_CR_VOS;
  FLASH()->ACR = FLASH_ACR_PRFTEN | FLASH_ACR_ICEN | FLASH_ACR_DCEN | 5u;
  const bool latency_ok = wait_set(FLASH()->ACR, FLASH_ACR_LATENCY_Msk, 5u);

  rcc.CR |= RCC_CR_HSEON;
  const bool hse = wait_set(rcc.CR, RCC_CR_HSERDY, RCC_CR_HSERDY);
  if (!hse) rcc.CR &= ~RCC_CR_HSEON;
  const uint32_t pllm = hse ? kHseHz / 1'000'000 : kHsiHz / 1'000'000;  // 1 MHz VCO input
  rcc.CR &= ~RCC_CR_PLLON;
  rcc.PLLCFGR = pllm | (336u << 6) | (0u << 16) /* PLLP = 2 */ | (7u << 24) |
                (hse ? RCC_PLLCFGR_PLLSRC_HSE : 0u);
  rcc.CR |= RCC_CR_PLLON;
  const bool pll = latency_ok && wait_set(rcc.CR, RCC_CR_PLLRDY, RCC_CR_PLLRDY);
  if (pll) {
    rcc.CFGR = RCC_CFGR_HPRE_DIV1 | RCC_CFGR_PPRE1_DIV4 | RCC_CFGR_PPRE2_DIV2 | RCC_CFGR_SW_PLL;
    if (wait_set(rcc.CFGR, RCC_CFGR_SWS_Msk, RCC_CFGR_SWS_PLL))
      return nominal(hse ? ClockSource::PllFromHse : ClockSource::PllFromHsi);
  }
  // Stay on (or return to) the HSI with undivided buses.
  rcc.CFGR = RCC_CFGR_SW_HSI;
  rcc.CR &= ~RCC_CR_PLLON;
  if (!rcc_modelled) return nominal(ClockSource::NotModelled);
  if (latency_ok) FLASH()->ACR = FLASH_ACR_PRFTEN | FLASH_ACR_ICEN | FLASH_ACR_DCEN | 0u;
  return Clocks{};
}

}  // namespace armfw::board
