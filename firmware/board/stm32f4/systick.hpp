// SysTick as the 1 kHz timebase (the control loop's clock). The handler only counts; the main
// loop runs one control tick per elapsed millisecond, so a late loop catches up, never skips.
//
//   systick_init(clocks.sysclk_hz);   ...   uint32_t now = systick_ms();
#pragma once

#include <cstdint>

namespace armfw::board {

// Starts SysTick at 1 kHz from the processor clock; the handler runs at the lowest priority.
void systick_init(uint32_t hclk_hz);

// Milliseconds since systick_init (wraps after 49 days).
uint32_t systick_ms();

}  // namespace armfw::board
