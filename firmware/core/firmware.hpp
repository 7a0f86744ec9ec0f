// The firmware as one object: everything the MCU does, independent of the board.
//
//   Hal& hal = board_hal();
//   armfw::Firmware fw(hal);
//   fw.boot(stored_config_or_null, last_fault);   // sends the READY banner
//   loop: fw.on_rx(bytes, n) as bytes arrive;  fw.tick() once per millisecond (1 kHz)
//
// No heap, no exceptions; every buffer is a member sized at compile time. The object is large
// (a few KB): give it static storage.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/arm.hpp"
#include "core/arm_config.hpp"
#include "core/hal.hpp"
#include "core/protocol.hpp"
#include "core/servo_map.hpp"

namespace armfw {

class Firmware {
 public:
  explicit Firmware(Hal& hal);

  // Start with the stored configuration (nullptr = defaults) and the fault recorded before the
  // reset (FaultCode, 0 = none). Sends the READY banner.
  void boot(const ArmConfig* stored, uint32_t last_fault);

  // Bytes received from the serial port (any chunking).
  void on_rx(const uint8_t* data, size_t n);

  // One control period of 1 ms: supervisor, motion interpolation, servo output, telemetry.
  void tick();

  const Arm& arm() const { return arm_; }
  uint32_t uptime_ms() const { return uptime_ms_; }

 private:
  Hal& hal_;
  Arm arm_;
  Protocol protocol_;
  ServoClock servo_clock_;
  uint32_t uptime_ms_ = 0;
  uint32_t rx_overruns_seen_ = 0;  // the HAL's count at the last tick
};

}  // namespace armfw
