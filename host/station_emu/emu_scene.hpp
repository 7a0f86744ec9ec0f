// The emulated world at a time t, for the EDM and the overview camera.
//
// Config coordinates are the instrument frame S of eqs. 9-11 (x: Hz = 0, y: Hz = 100 gon,
// z: up; left-handed). host/sim works in right-handed frames, so the world handed to it is
// W = (x, -y, z) of S: same points, y mirrored. The target is a textured box on the rail whose
// large face turns towards the instrument; the ground is a textured plane at ground_z.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/affine.hpp>

#include <optional>

#include "emu_config.hpp"
#include "sim/scene.hpp"

namespace sg::station_emu {

class EmuScene {
 public:
  explicit EmuScene(const EmuConfig& config);

  // Centre of the target at time t, instrument frame S (m).
  cv::Vec3d target_position(double t) const;
  // The world at time t, every pose in W (sim::SimScene's "camera frame" slot holds W).
  sim::SimScene world_at(double t) const;
  // Distance from the instrument's origin along the line of sight (hz, v) to the first
  // surface at time t; nullopt when the ray leaves the scene.
  std::optional<double> distance_along(double hz, double v, double t) const;

  // Pose of the overview camera (OpenCV axes) in W when the telescope points at (hz, v).
  cv::Affine3d camera_in_world(double hz, double v) const;
  // The world at t as seen from the camera: every pose re-expressed in the camera frame.
  sim::SimScene seen_from_camera(double t, double hz, double v) const;

  const EmuConfig& config() const { return cfg_; }

 private:
  EmuConfig cfg_;
};

// S <-> W (mirror of y).
cv::Vec3d s_to_w(const cv::Vec3d& p);

}  // namespace sg::station_emu
