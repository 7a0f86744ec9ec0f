// The MCU end of the armlink protocol: bytes in -> verified packets -> session rules ->
// the arm; replies, telemetry and heartbeats out. See docs/protocol.md.
#pragma once

#include <cstddef>
#include <cstdint>

#include "armlink.pb.h"
#include "codec/frame.hpp"
#include "codec/session.hpp"
#include "core/hal.hpp"

namespace armfw {

class Arm;

class Protocol {
 public:
  explicit Protocol(Hal& hal) : hal_(hal) {}

  // Unsolicited HelloReply with session_id 0: "I have just reset, you may talk now".
  void send_ready(const Arm& arm, uint32_t last_fault, uint32_t now_ms = 0);

  // Bytes from the serial port; complete frames are executed against `arm` at once.
  void on_rx(const uint8_t* data, size_t n, Arm& arm, uint32_t now_ms);

  // Sends the reply of a deferred command (a MoveToPose whose check ended), if one is ready.
  // Firmware::tick calls it after every Arm::tick; on_rx after every command.
  void flush_deferred(Arm& arm, uint32_t now_ms);

  // Telemetry to the host (unsolicited, ack = 0).
  void send_telemetry(const Arm& arm, uint32_t now_ms);
  void send_heartbeat(uint32_t now_ms);

  uint32_t rx_errors() const { return deframer_.errors() + decode_errors_; }
  const armlink::McuSession& session() const { return session_; }
  uint32_t last_tx_ms() const { return last_tx_ms_; }

 private:
  void handle(const armlink_Packet& p, Arm& arm, uint32_t now_ms);
  void send(armlink_Packet& p, uint32_t now_ms);
  void send_reply(uint32_t ack, const armlink_Reply& r, uint32_t now_ms);
  void send_hello_reply(const Arm& arm, uint32_t session_id, uint32_t now_ms);
  void persist(const armlink_ArmConfig& cfg, uint32_t seq);

  Hal& hal_;
  armlink::Deframer deframer_;
  armlink::McuSession session_;
  uint32_t tx_seq_ = 0;
  uint32_t decode_errors_ = 0;
  uint32_t last_tx_ms_ = 0;
  uint32_t boot_fault_ = 0;
  uint32_t executed_ = 0;  // commands executed this session, and a digest of their bytes,
  uint32_t digest_ = 0;    // so the host can prove exactly-once delivery (telemetry)
  // Scratch kept out of the stack: the MCU's stack is small.
  armlink_Packet rx_packet_ = armlink_Packet_init_zero;
  armlink_Packet tx_packet_ = armlink_Packet_init_zero;
  armlink_Reply reply_ = armlink_Reply_init_zero;
  uint8_t tx_frame_[armlink::kMaxFrame];
  uint8_t config_blob_[armlink_ArmConfig_size];
};

}  // namespace armfw
