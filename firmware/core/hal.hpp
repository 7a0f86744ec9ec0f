// What a board (or the emulator) provides to the firmware core. Implemented by
// firmware/board/<mcu>/ and firmware/emu/. All calls come from the main loop / control tick,
// never from an interrupt, and must not block.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/arm_config.hpp"

namespace armfw {

constexpr int kServoChannels = kMaxJoints + 1;  // six joints + the gripper

class Hal {
 public:
  // Queue bytes for the serial port. Returns the number accepted (the rest is dropped; the
  // protocol recovers by retransmission). Must not block.
  virtual size_t serial_write(const uint8_t* data, size_t n) = 0;

  // Servo outputs in microseconds, index 0..5 joints, 6 gripper. 0 means "output off"
  // (no pulses: the servo goes limp) — used only in a fault before any position is known.
  virtual void set_servo_pulses(const float pulse_us[kServoChannels]) = 0;

  // Measured joint positions if the board has feedback; false = none (open loop).
  virtual bool read_joint_positions(float q[kMaxJoints]) {
    (void)q;
    return false;
  }

  // Bytes the serial receiver has lost since boot (hardware overrun, full receive ring), a
  // running count. The core turns an increase into FAULT_RX_OVERFLOW.
  virtual uint32_t rx_overruns() { return 0; }

  // Persist a configuration blob (already CRC-protected by the core). false = write failed.
  virtual bool persist_config(const uint8_t* blob, size_t n) {
    (void)blob;
    (void)n;
    return false;
  }

 protected:
  ~Hal() = default;
};

}  // namespace armfw
