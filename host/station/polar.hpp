// Polar measurements to Cartesian coordinates (the IATS paper's eqs. 9-11, after Torge):
//
//   x = s cos Hz sin V      (9)
//   y = s sin Hz sin V      (10)
//   z = s cos V             (11)
//
// in the instrument frame: origin at the intersection of the trunnion and standing axes,
// x towards Hz = 0, y towards Hz = 100 gon (90 deg clockwise seen from above), z to the zenith.
// With Hz clockwise this frame is left-handed, the geodetic convention (x north, y east, z up)
// the paper uses. to_world() then places the instrument in a site frame of the same convention
// (station_pose.hpp).
#pragma once

#include <Eigen/Core>

#include "station/station_pose.hpp"

namespace sg::station {

// Instrument-frame point of a slope distance s (m) at angles hz, v (rad).
Eigen::Vector3d polar_to_local(double hz, double v, double s);

// Site-frame point: pose.position + pose.rotation * polar_to_local(hz, v, s).
Eigen::Vector3d polar_to_world(const StationPose& pose, double hz, double v, double s);

// The unit line of sight at (hz, v) in the instrument frame (polar_to_local with s = 1).
Eigen::Vector3d line_of_sight(double hz, double v);

// The inverse: angles and slope distance of an instrument-frame point (hz in [0, 2 pi),
// v in [0, pi]); the point must not be the origin.
struct Polar {
  double hz, v, s;
};
Polar local_to_polar(const Eigen::Vector3d& p);

}  // namespace sg::station
