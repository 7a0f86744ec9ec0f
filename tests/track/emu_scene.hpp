// station-emu scenes for the tracking tests: the default rail at 10 m with the target held
// still (calibration) or moved by a script, and the helpers to aim at it and teach it from the
// emulator's own camera.
#pragma once

#include <Eigen/Core>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>
#include <numbers>
#include <string>

#include "station/camera_client.hpp"
#include "station_emu_fixture.hpp"
#include "track/target.hpp"

namespace sg::test {

// A scene file: the default rail 10 m away with the default 50 x 50 cm target (~115 px in the
// TS16's camera at 10 m), moved by `script` (pairs of time s, distance m along the rail; empty:
// held still).
inline std::string write_rail_scene(const std::string& path, const std::string& script = "") {
  std::ofstream f(path);
  f << "%YAML:1.0\n"
       "rail: { start: [ 10.0, -2.0, -1.45 ], end: [ 10.0, 2.0, -1.45 ] }\n"
       "target: { size: [ 0.5, 0.5, 0.02 ], texture: \"baboon\", texel_m: 0.0013 }\n"
       "script: [ "
    << (script.empty() ? "0.0, 0.0, 1000.0, 0.0" : script) << " ]\nloop: 0\n";
  return path;
}

// The centre of the target's face at the rail's start: the trolley's centre line runs through
// (10, -2, -1.45) m, the face is half the box's depth (1 cm) nearer the instrument.
inline Eigen::Vector3d rail_start_face_centre() {
  const double r = std::sqrt(104.0);
  return {10.0 - 0.01 * 10.0 / r, -2.0 + 0.01 * 2.0 / r, -1.45};
}

// The pointing at the centre of the target's face at the rail's start (the point the loop
// then tracks: the one on the crosshair when the camera is calibrated). Not at the box's
// centre: that line of sight, 8 deg below the horizon, crosses the face 1.4 mm higher.
inline void rail_start_angles(double& hz, double& v) {
  const Eigen::Vector3d c = rail_start_face_centre();
  hz = std::atan2(c.y(), c.x()) + 2 * std::numbers::pi;
  v = std::atan2(std::hypot(c.x(), c.y()), c.z());
}

// Aims at the rail's start, grabs a frame and teaches the target from it (the face is ~115 px
// wide at 10.2 m, ~10 px below the centre: the camera sits 4.5 cm above the line of sight).
inline track::Target teach_from_emulator(station::TotalStation& ts, station::CameraClient& cam) {
  double hz = 0, v = 0;
  rail_start_angles(hz, v);
  ts.make_positioning(hz, v);
  const station::CameraFrame f = cam.grab();
  return track::teach(f.image, cv::Rect(320 - 52, 250 - 52, 104, 104));
}

}  // namespace sg::test
