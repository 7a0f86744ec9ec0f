// armfw::ArmConfig <-> armlink_ArmConfig (the wire form). Used by the MCU and by the host,
// so both sides agree on every field.
#pragma once

#include "armlink.pb.h"
#include "core/arm_config.hpp"

namespace armfw {

// A pose (m, quaternion w x y z) in its wire form, both fields present.
void pose_to_wire(const Pose3& p, armlink_Pose* w);

void config_to_wire(const ArmConfig& in, armlink_ArmConfig* out);

// Copies the wire form into *out and validates it; *out is untouched when the result is not ok.
ConfigError config_from_wire(const armlink_ArmConfig& in, ArmConfig* out);

// A stored configuration blob (its nanopb-encoded wire form, as Protocol persists it) decoded
// and validated into *out; false = not decodable or not valid. Not reentrant (the decoded wire
// form is too large for an MCU stack and lives in static storage).
bool config_from_blob(const uint8_t* blob, size_t n, ArmConfig* out);

}  // namespace armfw
