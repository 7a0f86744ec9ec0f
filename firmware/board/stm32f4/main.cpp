// armfw on the STM32F405/407: bring the board up, then run the portable core.
//
//   reset -> clocks (timeouts everywhere) -> SysTick 1 kHz -> USART1 -> PWM -> IWDG
//         -> stored configuration -> Firmware::boot (READY banner)
//   loop:  received bytes -> Firmware::on_rx;  one Firmware::tick per elapsed millisecond;
//          refresh the watchdog;  sleep until the next interrupt.
#include <new>

#include "board/stm32f4/board_hal.hpp"
#include "board/stm32f4/clock.hpp"
#include "board/stm32f4/fault_record.hpp"
#include "board/stm32f4/iwdg.hpp"
#include "board/stm32f4/pwm.hpp"
#include "board/stm32f4/registers.hpp"
#include "board/stm32f4/systick.hpp"
#include "board/stm32f4/usart.hpp"
#include "core/firmware.hpp"

namespace {

// Static storage without static constructors or destructors: built in main, never destroyed.
alignas(armfw::board::BoardHal) unsigned char g_hal_storage[sizeof(armfw::board::BoardHal)];
alignas(armfw::Firmware) unsigned char g_fw_storage[sizeof(armfw::Firmware)];
alignas(armfw::ArmConfig) unsigned char g_config_storage[sizeof(armfw::ArmConfig)];

}  // namespace

int main() {
  using namespace armfw::board;
  const LastReset last = take_last_reset();
  const Clocks clocks = clock_init();
  systick_init(clocks.sysclk_hz);
  usart1_init(clocks.apb2_hz, kUsartBaud);
  pwm_init(clocks.apb1_timer_hz, 50);
  iwdg_start(kIwdgTimeoutMs);

  auto* hal = new (g_hal_storage) BoardHal();
  auto* fw = new (g_fw_storage) armfw::Firmware(*hal);
  auto* stored_config = new (g_config_storage) armfw::ArmConfig();
  const bool stored = load_stored_config(stored_config);
  hal->set_servo_rate(stored ? stored_config->servo_rate_hz : 50u);
  fw->boot(stored ? stored_config : nullptr, last.fault_code);

  uint32_t ticked_ms = systick_ms();
  uint8_t rx[128];
  for (;;) {
    for (size_t n; (n = usart1_read(rx, sizeof rx)) > 0;) fw->on_rx(rx, n);
    const uint32_t now = systick_ms();
    while (ticked_ms != now) {
      ++ticked_ms;
      fw->tick();
      hal->set_servo_rate(fw->arm().config().servo_rate_hz);
    }
    iwdg_refresh();
    // Sleep unless a byte arrived or a tick elapsed while the loop was busy.
    stm32::disable_irq();
    if (usart1_rx_empty() && systick_ms() == ticked_ms) stm32::wait_for_interrupt();
    stm32::enable_irq();
  }
}
