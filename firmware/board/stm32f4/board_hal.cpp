#include "board/stm32f4/board_hal.hpp"

#include "board/stm32f4/config_store.hpp"
#include "board/stm32f4/pwm.hpp"
#include "board/stm32f4/usart.hpp"
#include "core/config_wire.hpp"

namespace armfw::board {

size_t BoardHal::serial_write(const uint8_t* data, size_t n) {
  return usart1_write(data, n);
}

void BoardHal::set_servo_pulses(const float pulse_us[armfw::kServoChannels]) {
  static_assert(armfw::kServoChannels == kPwmChannels);
  if (rate_hz_ != applied_rate_hz_) {
    pwm_set_rate(rate_hz_);
    applied_rate_hz_ = rate_hz_;
  }
  pwm_set_us(pulse_us);
}

bool BoardHal::persist_config(const uint8_t* blob, size_t n) {
  return config_store_save(blob, n);
}

uint32_t BoardHal::rx_overruns() {
  return usart1_stats().rx_overruns;
}

void BoardHal::set_servo_rate(uint32_t rate_hz) {
  rate_hz_ = rate_hz;
}

// The stored blob is the configuration in its wire form (a nanopb-encoded armlink.ArmConfig),
// so the board decodes it with the very code that accepts SetConfig.
bool load_stored_config(armfw::ArmConfig* out) {
  const ConfigBlob blob = config_store_load();
  return blob.data != nullptr && armfw::config_from_blob(blob.data, blob.size, out);
}

}  // namespace armfw::board
