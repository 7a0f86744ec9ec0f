// The STM32F4 board as the firmware core sees it (armfw::Hal): USART1, the seven PWM outputs
// and the configuration sector. Open loop: hobby servos report no position.
#pragma once

#include "core/arm_config.hpp"
#include "core/hal.hpp"

namespace armfw::board {

class BoardHal final : public armfw::Hal {
 public:
  size_t serial_write(const uint8_t* data, size_t n) override;
  void set_servo_pulses(const float pulse_us[armfw::kServoChannels]) override;
  bool persist_config(const uint8_t* blob, size_t n) override;
  // USART1's lost bytes (hardware overrun or full RX ring), counted by its interrupt.
  uint32_t rx_overruns() override;

  // Follows the configured servo frame rate (applied with the next pulse update).
  void set_servo_rate(uint32_t rate_hz);

 private:
  uint32_t rate_hz_ = 50;
  uint32_t applied_rate_hz_ = 50;
};

// The configuration stored in flash, decoded and validated into *out; false = none or invalid.
bool load_stored_config(armfw::ArmConfig* out);

}  // namespace armfw::board
