#include "board/stm32f4/iwdg.hpp"

#include "board/stm32f4/registers.hpp"

namespace armfw::board {
namespace {

constexpr uint32_t kLsiHz = 32'000;
constexpr uint32_t kPollLimit = 100'000;  // PVU/RVU clear after ~5 LSI periods (~150 us)

void wait_not_busy() {
  for (uint32_t i = 0; i < kPollLimit; ++i)
    if ((stm32::IWDG()->SR & (stm32::IWDG_SR_PVU | stm32::IWDG_SR_RVU)) == 0) return;
}

}  // namespace

void iwdg_set_timeout_ms(uint32_t timeout_ms) {
  // Smallest prescaler 4 << pr (pr 0..6) whose 12-bit reload covers the timeout.
  uint32_t pr = 0;
  uint32_t ticks = 0;
  for (; pr <= 6; ++pr) {
    const uint32_t div = 4u << pr;
    ticks = uint32_t((uint64_t(timeout_ms) * kLsiHz) / (1000u * div));
    if (ticks <= 0xFFF) break;
  }
  if (pr > 6) {
    pr = 6;
    ticks = 0xFFF;
  }
  if (ticks < 1) ticks = 1;
  wait_not_busy();
  stm32::IWDG()->KR = stm32::IWDG_KEY_ENABLE;
  stm32::IWDG()->PR = pr;
  stm32::IWDG()->RLR = ticks;
  wait_not_busy();
  stm32::IWDG()->KR = stm32::IWDG_KEY_RELOAD;
}

void iwdg_start(uint32_t timeout_ms) {
  stm32::IWDG()->KR = stm32::IWDG_KEY_START;
  iwdg_set_timeout_ms(timeout_ms);
}

void iwdg_refresh() {
  stm32::IWDG()->KR = stm32::IWDG_KEY_RELOAD;
}

}  // namespace armfw::board
