#include "codec/packet.hpp"

#include <pb_decode.h>
#include <pb_encode.h>

namespace armlink {

static_assert(armlink_Packet_size <= kMaxPayload, "kMaxPayload must hold the largest Packet");

size_t packet_encode(const armlink_Packet& p, uint8_t* out, size_t cap) {
  pb_ostream_t os = pb_ostream_from_buffer(out, cap);
  if (!pb_encode(&os, armlink_Packet_fields, &p)) return 0;
  return os.bytes_written;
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
