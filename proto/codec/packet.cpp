#include "codec/packet.hpp"

#include <pb_decode.h>
#include <pb_encode.h>

namespace armlink {

static_assert(armlink_Packet_size <= kMaxPayload, "kMaxPayload must hold the largest Packet");

size_t packet_to_frame(const armlink_Packet& p, uint8_t* out, size_t cap) {
  uint8_t buf[kMaxPayload];
  pb_ostream_t os = pb_ostream_from_buffer(buf, sizeof buf);
  if (!pb_encode(&os, armlink_Packet_fields, &p)) return 0;
  return frame_encode(buf, os.bytes_written, out, cap);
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
