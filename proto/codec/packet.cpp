#include "codec/packet.hpp"

#include <pb_decode.h>
#include <pb_encode.h>

#include <cstring>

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

// ---- Telemetry by hand -----------------------------------------------------------------------
// The controller sends a Telemetry every 50 ms from its 1 kHz tick; nanopb's generic walk over
// its 16 fields costs ~10k instructions on the M4, a direct writer a fraction of that. It writes
// exactly what pb_encode writes for armlink.Telemetry (proto/armlink.proto field numbers; proto3
// scalars omitted when all their bytes are zero, as nanopb decides; repeated floats packed; the
// optional tcp Pose when has_tcp). tests/firmware/packet_encode_test.cpp compares the two on
// random telemetry, so a schema change that this writer misses fails there.
struct Writer {
  uint8_t* p;
  size_t cap;
  size_t n = 0;
  bool ok = true;
  void byte(uint32_t b) {
    if (n < cap) {
      p[n++] = uint8_t(b);
    } else {
      ok = false;
    }
  }
  void varint(uint32_t v) {
    while (v >= 0x80) {
      byte((v & 0x7Fu) | 0x80u);
      v >>= 7;
    }
    byte(v);
  }
  void tag(uint32_t field, uint32_t wire_type) { varint(field << 3 | wire_type); }
  void fixed32(uint32_t v) {
    byte(v);
    byte(v >> 8);
    byte(v >> 16);
    byte(v >> 24);
  }
  void u32(uint32_t field, uint32_t v) {
    if (v == 0) return;
    tag(field, 0);
    varint(v);
  }
  void f32(uint32_t field, float v) {
    uint32_t u;
    std::memcpy(&u, &v, 4);
    if (u == 0) return;  // +0.0 only: nanopb sends -0.0
    tag(field, 5);
    fixed32(u);
  }
  void packed(uint32_t field, const float* v, pb_size_t count) {
    if (count == 0) return;
    tag(field, 2);
    varint(uint32_t(count) * 4);
    for (pb_size_t i = 0; i < count; ++i) {
      uint32_t u;
      std::memcpy(&u, &v[i], 4);
      fixed32(u);
    }
  }
};

size_t f32_size(float v) {
  uint32_t u;
  std::memcpy(&u, &v, 4);
  return u == 0 ? 0 : 5;
}

bool encode_telemetry(const armlink_Telemetry& t, uint8_t* out, size_t cap, size_t* len) {
  constexpr pb_size_t kMax = sizeof t.q / sizeof t.q[0];
  if (t.q_count > kMax || t.qd_count > kMax || t.q_cmd_count > kMax) return false;
  Writer w{out, cap};
  w.u32(1, t.uptime_ms);
  w.u32(2, uint32_t(t.state));
  w.u32(3, uint32_t(t.phase));
  w.packed(4, t.q, t.q_count);
  w.packed(5, t.qd, t.qd_count);
  w.packed(6, t.q_cmd, t.q_cmd_count);
  w.u32(7, t.gripper_closed ? 1 : 0);
  w.u32(8, uint32_t(t.fault));
  w.u32(9, t.last_seq);
  w.u32(10, t.rx_errors);
  if (t.has_tcp) {
    const armlink_Vec3& p = t.tcp.position;
    const armlink_Quat& q = t.tcp.orientation;
    const size_t np = f32_size(p.x) + f32_size(p.y) + f32_size(p.z);
    const size_t nq = f32_size(q.w) + f32_size(q.x) + f32_size(q.y) + f32_size(q.z);
    const size_t pose = (t.tcp.has_position ? 2 + np : 0) + (t.tcp.has_orientation ? 2 + nq : 0);
    w.tag(11, 2);
    w.varint(uint32_t(pose));  // < 128: one byte, as are the two lengths below
    if (t.tcp.has_position) {
      w.tag(1, 2);
      w.varint(uint32_t(np));
      w.f32(1, p.x);
      w.f32(2, p.y);
      w.f32(3, p.z);
    }
    if (t.tcp.has_orientation) {
      w.tag(2, 2);
      w.varint(uint32_t(nq));
      w.f32(1, q.w);
      w.f32(2, q.x);
      w.f32(3, q.y);
      w.f32(4, q.z);
    }
  }
  w.f32(12, t.motion_remaining_s);
  w.u32(13, t.executed);
  w.u32(14, t.command_digest);
  w.u32(15, t.rx_overruns);
  w.u32(16, t.checking_seq);
  *len = w.n;
  return w.ok;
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
  size_t inner = 0;
  if (p.body.reply.which_body == armlink_Reply_telemetry_tag) {
    if (!encode_telemetry(p.body.reply.body.telemetry, out + kHeaderRoom, cap - kHeaderRoom,
                          &inner))
      return 0;
  } else {
    pb_ostream_t body = pb_ostream_from_buffer(out + kHeaderRoom, cap - kHeaderRoom);
    if (!pb_encode(&body, fields, msg)) return 0;
    inner = body.bytes_written;
  }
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
