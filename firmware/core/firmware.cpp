#include "core/firmware.hpp"

namespace armfw {

namespace {
constexpr uint32_t kHeartbeatMs = 200;  // MCU -> host liveness when telemetry is off or slow
}

Firmware::Firmware(Hal& hal) : hal_(hal), protocol_(hal) {}

void Firmware::boot(const ArmConfig* stored, uint32_t last_fault) {
  if (stored && validate(*stored).ok) arm_.configure(*stored);
  arm_.set_fault_from_boot(last_fault);
  float pulses[kServoChannels];
  arm_.servo_pulses(pulses);
  hal_.set_servo_pulses(pulses);
  protocol_.send_ready(arm_, last_fault);
}

void Firmware::on_rx(const uint8_t* data, size_t n) {
  protocol_.on_rx(data, n, arm_, uptime_ms_);
}

void Firmware::tick() {
  ++uptime_ms_;
  float q[kMaxJoints];
  if (hal_.read_joint_positions(q)) arm_.set_measured(q);
  const armlink_FaultCode fault_before = arm_.fault();
  const uint32_t overruns = hal_.rx_overruns();
  if (overruns != rx_overruns_seen_) {
    arm_.note_rx_overflow(overruns - rx_overruns_seen_);
    rx_overruns_seen_ = overruns;
  }
  // A state, phase or fault change is told at once.
  const bool changed = arm_.tick(0.001f, uptime_ms_) || arm_.fault() != fault_before;
  protocol_.flush_deferred(arm_, uptime_ms_);  // a MoveToPose check over: its reply, then telemetry

  const ArmConfig& cfg = arm_.config();
  // Servo outputs at the servo frame rate, sampled from the 1 kHz interpolation.
  if (servo_clock_.rate() != cfg.servo_rate_hz) servo_clock_.set_rate(cfg.servo_rate_hz);
  if (servo_clock_.tick()) {
    float pulses[kServoChannels];
    arm_.servo_pulses(pulses);
    hal_.set_servo_pulses(pulses);
  }
  if (arm_.state() == armlink_ArmState_STATE_DISCONNECTED) {
    if (uptime_ms_ - protocol_.last_tx_ms() >= 1000)
      protocol_.send_ready(arm_, arm_.boot_fault(), uptime_ms_);
    return;
  }
  const uint32_t tp = cfg.telemetry_period_ms;
  if (changed || (tp > 0 && uptime_ms_ % tp == 0)) {
    protocol_.send_telemetry(arm_, uptime_ms_);
  } else if (uptime_ms_ - protocol_.last_tx_ms() >= kHeartbeatMs) {
    protocol_.send_heartbeat(uptime_ms_);
  }
}

}  // namespace armfw
