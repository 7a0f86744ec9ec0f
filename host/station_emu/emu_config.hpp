// What station-emu emulates: the instrument (identity, motors, EDM, camera) and the scene (a
// target on a rail moving by a script, on flat ground). Read from YAML (cv::FileStorage);
// every key is optional, the defaults are the TS16 of the IATS paper and a target on a rail
// 10 m away. Coordinates are the instrument frame of eqs. 9-11 (x towards Hz = 0, y towards
// Hz = 100 gon, z up; metres, radians, seconds).
//
//   %YAML:1.0
//   instrument: { name: "TS16", serial: 3012345, release: 7, version: 20, subversion: 1 }
//   start: { hz: 0.0, v: 1.5707963 }             # telescope at power-on
//   motors: { max_speed: 3.1416, max_accel: 6.2832 }   # rad/s, rad/s^2 (200 gon/s, 400 gon/s^2)
//   edm: { static_mm: 1.0, static_ppm: 1.5, tracking_mm: 3.0, tracking_ppm: 1.5,
//          min_range: 1.0, max_range: 500.0, angle_mgon: 0.3 }
//   camera: { width: 640, height: 480, fov_h_deg: 15.5, fov_v_deg: 11.7, fps: 30,
//             offset: [0.0, -0.045, 0.0] }        # camera centre in the telescope frame
//                                                 # (x right, y down, z along the sight), m;
//                                                 # fps: exposures at most this often (the
//                                                 # TS16's <= 30 images/s; 0: no limit)
//   ground_z: -1.6                                # the ground plane below the axes, m
//   rail: { start: [10.0, -2.0, -1.45], end: [10.0, 2.0, -1.45] }   # target centre's path
//   target: { size: [0.5, 0.5, 0.02], texture: "baboon", texel_m: 0.0013 }
//   script: [ 0.0, 0.0,   2.0, 0.0,   10.0, 4.0 ] # pairs: time (s), distance along the rail
//                                                 # (m from start), linear in between
//   loop: 0                                       # 1: repeat the script
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <utility>
#include <vector>

#include "axis.hpp"
#include "edm_model.hpp"

namespace sg::station_emu {

struct InstrumentIdentity {
  std::string name = "TS16";
  long serial = 3012345;
  int release = 7, version = 20, subversion = 1;
};

struct CameraSpec {
  int width = 640, height = 480;
  double fov_h_deg = 15.5, fov_v_deg = 11.7;
  cv::Vec3d offset{0.0, -0.045, 0.0};
  double fps = 30;  // a request sooner than 1 / fps after the last exposure waits for it
};

struct RailScript {
  std::vector<std::pair<double, double>> keys{{0.0, 0.0}};  // (t, s), t increasing
  bool loop = false;
  // Distance along the rail at time t (held before the first and after the last key).
  double at(double t) const;
};

struct EmuConfig {
  InstrumentIdentity identity;
  double start_hz = 0.0, start_v = 1.5707963267948966;
  AxisLimits motors;
  EdmSpec edm;
  CameraSpec camera;
  double ground_z = -1.6;
  cv::Vec3d rail_start{10.0, -2.0, -1.45}, rail_end{10.0, 2.0, -1.45};
  // 50 x 50 cm: ~115 px in the camera at 10 m. The TS16 zooms its overview camera (2x, 4x) on
  // a small or far target, which the emulator does not; a 25 cm target at 2x zoom is this
  // image. (A 25 cm one at zoom 1 shows ~57 px: the tracker finds it, enlarged 4x, at about
  // four times the cost per frame and with half the features.)
  cv::Vec3d target_size{0.5, 0.5, 0.02};
  std::string target_texture = "baboon";
  double target_texel_m = 0.0013;  // one 384 px texture across the 50 cm face
  RailScript script;
};

// Reads a scene file. Throws std::runtime_error naming the file and the key.
EmuConfig load_emu_config(const std::string& path);

}  // namespace sg::station_emu
