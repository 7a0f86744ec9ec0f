// The simulator as a camera: a camera::StereoSource that renders a generated scene.
#pragma once

#include <memory>

#include "camera/stereo_source.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"

namespace sg::sim {

struct SimSourceOptions {
  uint64_t seed = 1;
  SceneOptions scene;
  int new_scene_every = 0;               // frames per scene; 0 = one scene for the whole stream
  uint64_t max_frames = 0;               // 0 = unbounded; after it next() returns std::nullopt
  int64_t frame_period_ns = 33'333'333;  // timestamps advance by this (about 30 Hz)
  int supersample = 1;
  std::string texture_dir;  // empty: the project's textures
};

class SimStereoSource : public camera::StereoSource {
 public:
  SimStereoSource(const calib::StereoCalibration& calib, SimSourceOptions options = {});

  // Renders the next frame (never waits; the timeout is not needed).
  std::optional<camera::StereoFrame> next(std::chrono::milliseconds timeout) override;
  std::string describe() const override;

  // The scene of the frame most recently returned (ground truth), and the true calibration.
  const SimScene& scene() const { return scene_; }
  const calib::StereoCalibration& calibration() const { return renderer_.calibration(); }

 private:
  SimSourceOptions opt_;
  std::shared_ptr<const TextureSet> textures_;
  StereoRenderer renderer_;
  SimScene scene_;
  uint64_t index_ = 0;
};

}  // namespace sg::sim
