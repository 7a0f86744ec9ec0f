// armlink.Packet <-> bytes on the wire (nanopb + framing), no heap.
#pragma once
#include <cstddef>
#include <cstdint>

#include "armlink.pb.h"
#include "codec/frame.hpp"

namespace armlink {

// Encodes `p` and frames it. Returns the frame length, 0 if it does not fit.
size_t packet_to_frame(const armlink_Packet& p, uint8_t* out, size_t cap);

// Encodes `p` (no framing). Returns the payload length, 0 if it does not fit.
size_t packet_encode(const armlink_Packet& p, uint8_t* out, size_t cap);

// Decodes a verified payload (from Deframer). False if nanopb rejects it or no body is set.
bool packet_from_payload(const uint8_t* payload, size_t len, armlink_Packet* p);

// Size of the nanopb encoding alone (for statistics and tests).
size_t packet_encoded_size(const armlink_Packet& p);

}  // namespace armlink
