#include "codec/packet.hpp"

#include <pb_decode.h>
#include <pb_encode.h>

namespace armlink {

static_assert(armlink_Packet_size <= kMaxPayload, "kMaxPayload must hold the largest Packet");

namespace {

// The message a Reply's oneof holds, with its field number.
bool reply_member(const armlink_Reply& r, const pb_msgdesc_t** fields, const void** msg) {
  switch (r.which_body) {
    case armlink_Reply_ack_tag:
      *fields = armlink_Ack_fields;
      *msg = &r.body.ack;
      return true;
    case armlink_Reply_nack_tag:
      *fields = armlink_Nack_fields;
      *msg = &r.body.nack;
      return true;
    case armlink_Reply_telemetry_tag:
      *fields = armlink_Telemetry_fields;
      *msg = &r.body.telemetry;
      return true;
    case armlink_Reply_config_tag:
      *fields = armlink_ArmConfig_fields;
      *msg = &r.body.config;
      return true;
    default:
      return false;
  }
}

size_t varint_size(size_t v) {
  size_t n = 1;
  while (v >= 0x80) {
    v >>= 7;
    ++n;
  }
  return n;
}

}  // namespace

// nanopb learns a submessage's length by encoding it once into a sizing stream before encoding
// it for real, at every level: a Telemetry inside Reply inside Packet was encoded four times
// (its Pose eight). Every MCU -> host reply is such a packet, so here the reply's member is
// encoded once and the two enclosing headers are written around it. The bytes are the ones
// pb_encode writes (field order, proto3 zero omission; tests/firmware checks they agree).
size_t packet_encode(const armlink_Packet& p, uint8_t* out, size_t cap) {
  const pb_msgdesc_t* fields = nullptr;
  const void* msg = nullptr;
  if (p.which_body != armlink_Packet_reply_tag || !reply_member(p.body.reply, &fields, &msg)) {
    pb_ostream_t os = pb_ostream_from_buffer(out, cap);
    if (!pb_encode(&os, armlink_Packet_fields, &p)) return 0;
    return os.bytes_written;
  }
  // The member first, at the end of the buffer's worst-case header room, then moved down.
  constexpr size_t kHeaderRoom = 2 * 6 + 2 * 6;  // seq, ack; two tags + lengths (varints)
  if (cap <= kHeaderRoom) return 0;
  pb_ostream_t body = pb_ostream_from_buffer(out + kHeaderRoom, cap - kHeaderRoom);
  if (!pb_encode(&body, fields, msg)) return 0;
  const size_t inner = body.bytes_written;
  uint8_t head[kHeaderRoom];
  pb_ostream_t hs = pb_ostream_from_buffer(head, sizeof head);
  const size_t reply_len = 1 + varint_size(inner) + inner;
  bool ok = true;
  if (p.seq != 0) ok = ok && pb_encode_tag(&hs, PB_WT_VARINT, 1) && pb_encode_varint(&hs, p.seq);
  if (p.ack != 0) ok = ok && pb_encode_tag(&hs, PB_WT_VARINT, 2) && pb_encode_varint(&hs, p.ack);
  ok = ok && pb_encode_tag(&hs, PB_WT_STRING, armlink_Packet_reply_tag) &&
       pb_encode_varint(&hs, reply_len) &&
       pb_encode_tag(&hs, PB_WT_STRING, p.body.reply.which_body) && pb_encode_varint(&hs, inner);
  if (!ok) return 0;
  const size_t h = hs.bytes_written;
  for (size_t i = 0; i < inner; ++i) out[h + i] = out[kHeaderRoom + i];  // h <= kHeaderRoom
  for (size_t i = 0; i < h; ++i) out[i] = head[i];
  return h + inner;
}

size_t packet_to_frame(const armlink_Packet& p, uint8_t* out, size_t cap) {
  uint8_t buf[kMaxPayload];
  const size_t n = packet_encode(p, buf, sizeof buf);
  return n ? frame_encode(buf, n, out, cap) : 0;
}

bool packet_from_payload(const uint8_t* payload, size_t len, armlink_Packet* p) {
  *p = armlink_Packet_init_zero;
  pb_istream_t is = pb_istream_from_buffer(payload, len);
  if (!pb_decode(&is, armlink_Packet_fields, p)) return false;
  return p->which_body != 0;
}

size_t packet_encoded_size(const armlink_Packet& p) {
  size_t n = 0;
  if (!pb_get_encoded_size(&n, armlink_Packet_fields, &p)) return 0;
  return n;
}

}  // namespace armlink
