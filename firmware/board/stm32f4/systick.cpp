#include "board/stm32f4/systick.hpp"

#include "board/stm32f4/registers.hpp"

namespace armfw::board {
namespace {
volatile uint32_t g_ms = 0;  // written only by SysTick_Handler
}  // namespace

void systick_init(uint32_t hclk_hz) {
  using namespace armfw::board::stm32;
  SysTick()->CTRL = 0;
  SysTick()->LOAD = hclk_hz / 1000u - 1u;
  SysTick()->VAL = 0;
  SCB()->SHPR[2] = (SCB()->SHPR[2] & 0x00FFFFFFu) | (0xF0u << 24);  // SysTick priority 15
  SysTick()->CTRL = SysTick_CTRL_CLKSOURCE | SysTick_CTRL_TICKINT | SysTick_CTRL_ENABLE;
}

uint32_t systick_ms() {
  return g_ms;
}

}  // namespace armfw::board

extern "C" void SysTick_Handler() {
  armfw::board::g_ms = armfw::board::g_ms + 1;
}
