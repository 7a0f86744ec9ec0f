// Independent watchdog (RM0090 §21), clocked by the ~32 kHz LSI: it resets the MCU when the
// main loop stops refreshing it. Once started it cannot be stopped.
//
//   iwdg_start(250);   every loop: iwdg_refresh();
//   iwdg_set_timeout_ms(20000) around a flash sector erase (the CPU stalls on flash reads)
#pragma once

#include <cstdint>

namespace armfw::board {

constexpr uint32_t kIwdgTimeoutMs = 250;

void iwdg_start(uint32_t timeout_ms);
void iwdg_refresh();

// Reprograms prescaler and reload for a new timeout (nominal LSI 32 kHz, max ~32 s).
void iwdg_set_timeout_ms(uint32_t timeout_ms);

}  // namespace armfw::board
