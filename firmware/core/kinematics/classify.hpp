// Which closed-form inverse-kinematics class a D-H table belongs to. Called when a
// configuration arrives (set-configuration): a table outside the supported class is refused
// with a one-line reason.
//
// Supported: 6R ortho-parallel arms with a spherical wrist, standard D-H (core/arm_config.hpp):
//   alpha1 = +-pi/2, alpha2 = 0 (joints 2 and 3 parallel), alpha3, alpha4, alpha5 = +-pi/2,
//   a4 = a5 = d5 = 0 (axes 4, 5, 6 meet in the wrist centre), a2 != 0, (a3, d4) != 0.
//   Free: d1, a1 (shoulder offset), d2 + d3 (lateral offset), a3 (elbow offset), d4, and the
//   whole last link (a6, alpha6, d6) which only moves the flange rigidly off the wrist.
// This is the class of the PUMA 560, KUKA, ABB, Fanuc and most desktop servo arms.
#pragma once

#include <cstddef>

#include "core/arm_config.hpp"

namespace armfw {

enum class KinematicClass {
  kUnsupported = 0,
  kOrthoParallelSphericalWrist = 1,
};

// Returns the class; on kUnsupported writes a one-line reason ("joints[1].alpha: ...") into
// reason (if not null), always NUL-terminated.
KinematicClass classify(const ArmConfig& cfg, char* reason, size_t reason_size);

}  // namespace armfw
