#include "core/protocol.hpp"

#include <cstdio>

#include "codec/crc32c.hpp"
#include "codec/packet.hpp"

#include <pb_encode.h>
#include "core/arm.hpp"

namespace armfw {

void Protocol::send(armlink_Packet& p, uint32_t now_ms) {
  p.seq = ++tx_seq_;
  const size_t n = armlink::packet_to_frame(p, tx_frame_, sizeof tx_frame_);
  if (n > 0) hal_.serial_write(tx_frame_, n);
  last_tx_ms_ = now_ms;
}

void Protocol::send_reply(uint32_t ack, const armlink_Reply& r, uint32_t now_ms) {
  tx_packet_ = armlink_Packet_init_zero;
  tx_packet_.ack = ack;
  tx_packet_.which_body = armlink_Packet_reply_tag;
  tx_packet_.body.reply = r;
  send(tx_packet_, now_ms);
}

void Protocol::send_hello_reply(const Arm& arm, uint32_t session_id, uint32_t now_ms) {
  tx_packet_ = armlink_Packet_init_zero;
  tx_packet_.which_body = armlink_Packet_hello_reply_tag;
  armlink_HelloReply& h = tx_packet_.body.hello_reply;
  h.protocol_version = armlink_ProtocolVersion_PROTOCOL_VERSION_CURRENT;
  h.session_id = session_id;
  std::snprintf(h.firmware_build, sizeof h.firmware_build, "armfw %s", ARMFW_BUILD_ID);
  std::snprintf(h.arm_model, sizeof h.arm_model, "%s", arm.config().arm_model);
  h.joint_count = arm.config().joint_count;
  h.last_fault = boot_fault_;
  h.max_payload = armlink::kMaxPayload;
  h.heartbeat_timeout_ms = arm.heartbeat_timeout_ms_applied();
  send(tx_packet_, now_ms);
}

void Protocol::send_ready(const Arm& arm, uint32_t last_fault, uint32_t now_ms) {
  boot_fault_ = last_fault;
  send_hello_reply(arm, 0, now_ms);
}

void Protocol::on_rx(const uint8_t* data, size_t n, Arm& arm, uint32_t now_ms) {
  for (size_t i = 0; i < n; ++i) {
    if (!deframer_.push(data[i])) continue;
    if (!armlink::packet_from_payload(deframer_.payload(), deframer_.size(), &rx_packet_)) {
      ++decode_errors_;
      continue;
    }
    handle(rx_packet_, arm, now_ms);
  }
}

void Protocol::handle(const armlink_Packet& p, Arm& arm, uint32_t now_ms) {
  switch (p.which_body) {
    case armlink_Packet_hello_tag: {
      const armlink_Hello& hello = p.body.hello;
      if (hello.protocol_version != armlink_ProtocolVersion_PROTOCOL_VERSION_CURRENT) {
        // Answer with our version so the host can report the mismatch; open no session.
        send_ready(arm, boot_fault_, now_ms);
        return;
      }
      const bool fresh = session_.on_hello(hello.session_id);
      if (fresh) {
        executed_ = digest_ = 0;
        arm.drop_check();  // its reply would carry an old session's seq
      }
      arm.feed_watchdog(now_ms);
      arm.on_connect(fresh, hello.heartbeat_timeout_ms);
      send_hello_reply(arm, hello.session_id, now_ms);
      return;
    }
    case armlink_Packet_heartbeat_tag:
      if (session_.connected()) arm.feed_watchdog(now_ms);
      return;
    case armlink_Packet_command_tag: {
      if (!session_.connected()) {
        // No session: say so (unsequenced), never execute.
        reply_ = armlink_Reply_init_zero;
        reply_.which_body = armlink_Reply_nack_tag;
        reply_.body.nack.seq = p.seq;
        reply_.body.nack.reason = armlink_NackReason_NACK_NOT_CONNECTED;
        std::snprintf(reply_.body.nack.detail, sizeof reply_.body.nack.detail, "send Hello first");
        send_reply(p.seq, reply_, now_ms);
        return;
      }
      arm.feed_watchdog(now_ms);
      switch (session_.classify(p.seq)) {
        case armlink::McuSession::Verdict::kExecute:
          ++executed_;
          digest_ = armlink::crc32c(deframer_.payload(), deframer_.size(), digest_);
          arm.execute(p.seq, p.body.command, now_ms, &reply_);
          // A check this command cancelled is answered first, in order.
          if (arm.checking_seq() == p.seq) {
            flush_deferred(arm, now_ms);
            session_.defer(p.seq);  // answered when its check is over (flush_deferred)
            return;
          }
          flush_deferred(arm, now_ms);
          if (p.body.command.which_body == armlink_Command_set_config_tag &&
              p.body.command.body.set_config.persist && reply_.which_body == armlink_Reply_ack_tag)
            persist(p.body.command.body.set_config.config, p.seq);
          if (reply_.which_body == armlink_Reply_telemetry_tag) {
            reply_.body.telemetry.rx_errors = rx_errors();
            reply_.body.telemetry.executed = executed_;
            reply_.body.telemetry.command_digest = digest_;
          }
          session_.record(p.seq, reply_);
          send_reply(p.seq, reply_, now_ms);
          return;
        case armlink::McuSession::Verdict::kDuplicate:
          send_reply(p.seq, *session_.cached(p.seq), now_ms);
          return;
        case armlink::McuSession::Verdict::kIgnore:
        case armlink::McuSession::Verdict::kPending:  // its reply follows when the check ends
          return;
      }
      return;
    }
    default:
      ++decode_errors_;  // a packet type the MCU never receives
      return;
  }
}

void Protocol::flush_deferred(Arm& arm, uint32_t now_ms) {
  // Built in tx_packet_, not reply_: reply_ may hold the answer of the command being executed.
  uint32_t seq = 0;
  armlink_Reply& r = tx_packet_.body.reply;
  if (!arm.take_deferred_reply(&seq, &r)) return;
  session_.complete(seq, r);
  tx_packet_.ack = seq;
  tx_packet_.which_body = armlink_Packet_reply_tag;
  send(tx_packet_, now_ms);
}

// The stored blob is the configuration's wire form (nanopb armlink.ArmConfig); the board adds
// its own header, CRC and version. Applied but not stored is reported as NACK_FLASH.
void Protocol::persist(const armlink_ArmConfig& cfg, uint32_t seq) {
  pb_ostream_t os = pb_ostream_from_buffer(config_blob_, sizeof config_blob_);
  if (pb_encode(&os, armlink_ArmConfig_fields, &cfg) &&
      hal_.persist_config(config_blob_, os.bytes_written))
    return;
  reply_ = armlink_Reply_init_zero;
  reply_.which_body = armlink_Reply_nack_tag;
  reply_.body.nack.seq = seq;
  reply_.body.nack.reason = armlink_NackReason_NACK_FLASH;
  std::snprintf(reply_.body.nack.detail, sizeof reply_.body.nack.detail,
                "applied, but not written to flash");
}

// Telemetry and heartbeats are built in place in tx_packet_: a Packet is ~700 bytes (its union
// holds a whole ArmConfig), and zeroing and copying it cost the MCU's control tick more than
// the telemetry itself. nanopb encodes only the oneof member that is set, so stale bytes in the
// rest of the union never reach the wire.
void Protocol::send_telemetry(const Arm& arm, uint32_t now_ms) {
  tx_packet_.ack = 0;
  tx_packet_.which_body = armlink_Packet_reply_tag;
  tx_packet_.body.reply.which_body = armlink_Reply_telemetry_tag;
  armlink_Telemetry& t = tx_packet_.body.reply.body.telemetry;
  arm.telemetry(now_ms, &t);
  t.rx_errors = rx_errors();
  t.executed = executed_;
  t.command_digest = digest_;
  send(tx_packet_, now_ms);
}

void Protocol::send_heartbeat(uint32_t now_ms) {
  tx_packet_.ack = 0;
  tx_packet_.which_body = armlink_Packet_heartbeat_tag;
  tx_packet_.body.heartbeat = armlink_Heartbeat_init_zero;
  tx_packet_.body.heartbeat.uptime_ms = now_ms;
  send(tx_packet_, now_ms);
}

}  // namespace armfw
