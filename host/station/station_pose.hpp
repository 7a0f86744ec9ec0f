// Where the instrument stands in the site frame, and how it is turned.
//
// The station file (YAML, cv::FileStorage):
//
//   %YAML:1.0
//   position: [ 10.0, 20.0, 1.6 ]   # m, site frame, the instrument's axes intersection
//   hz_orientation: 0.5             # rad, optional: site azimuth of the instrument's Hz = 0
//   rotation: [ 1.0, 0.0, 0.0, 0.0 ] # optional instead: unit quaternion w, x, y, z (site from
//                                    # instrument) for an instrument that is not levelled
//
// A levelled instrument needs only hz_orientation: rotation = Rz(hz_orientation), so a point
// at Hz in the instrument frame lies at azimuth Hz + hz_orientation in the site frame.
#pragma once

#include <Eigen/Geometry>

#include <string>

namespace sg::station {

struct StationPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // site from instrument
};

// A levelled station at `position` whose Hz = 0 points to site azimuth hz_orientation.
StationPose levelled_station(const Eigen::Vector3d& position, double hz_orientation);

// Reads a station file. Throws std::runtime_error naming the file and the key.
StationPose load_station_pose(const std::string& path);

}  // namespace sg::station
