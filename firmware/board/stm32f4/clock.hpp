// Clock tree: 8 MHz HSE -> PLL -> 168 MHz SYSCLK, AHB 168 MHz, APB1 42 MHz, APB2 84 MHz
// (RM0090 §6.3.2: PLLM 8, PLLN 336, PLLP 2, PLLQ 7 for the 48 MHz USB clock).
//
// Every ready-flag poll has a timeout, so the firmware boots wherever a flag never sets:
//   - HSE does not start (no crystal)  -> PLL from the 16 MHz HSI, still 168 MHz;
//   - PLL does not lock                -> stay on HSI 16 MHz, buses undivided;
//   - even HSIRDY reads 0, which no real part does after reset -> the RCC is not modelled
//     (an emulator such as QEMU's netduinoplus2, whose core runs at a fixed 168 MHz):
//     report the nominal frequencies.
// The returned frequencies are what SysTick and the UART baud rate are computed from.
#pragma once

#include <cstdint>

namespace armfw::board {

enum class ClockSource : uint8_t { PllFromHse, PllFromHsi, Hsi, NotModelled };

struct Clocks {
  uint32_t sysclk_hz = 16'000'000;
  uint32_t apb1_hz = 16'000'000;  // TIM2..TIM7 run at 2x this when APB1 is divided
  uint32_t apb1_timer_hz = 16'000'000;
  uint32_t apb2_hz = 16'000'000;  // USART1
  ClockSource source = ClockSource::Hsi;
};

constexpr uint32_t kHseHz = 8'000'000;
constexpr uint32_t kHsiHz = 16'000'000;
constexpr uint32_t kSysclkHz = 168'000'000;

Clocks clock_init();

}  // namespace armfw::board
