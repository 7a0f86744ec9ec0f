// The simulator as a camera: a camera::StereoSource that renders one scene, new sensor noise
// every frame, stamped with the steady clock like a real camera.
//
//   sim::SimStereoSource cam(rig, textures, sim::generate_scene(rig, *textures, {}, seed));
//   auto frame = cam.next(std::chrono::milliseconds(100));
#pragma once

#include <memory>

#include "camera/stereo_source.hpp"
#include "sim/renderer.hpp"
#include "sim/scene.hpp"

namespace sg::sim {

struct SimSourceOptions {
  // Frames delivered (0 = unbounded). After the last one next() waits out its timeout and
  // returns std::nullopt, as a camera that has hung does.
  uint64_t max_frames = 0;
  int supersample = 1;  // renderer supersampling (1 = none)
};

class SimStereoSource : public camera::StereoSource {
 public:
  SimStereoSource(const calib::StereoCalibration& calib, std::shared_ptr<const TextureSet> textures,
                  SimScene scene, SimSourceOptions options = {});

  std::optional<camera::StereoFrame> next(std::chrono::milliseconds timeout) override;
  std::string describe() const override;

  // The scene rendered (ground truth), and the true calibration.
  const SimScene& scene() const { return scene_; }
  const calib::StereoCalibration& calibration() const { return renderer_.calibration(); }

 private:
  SimSourceOptions opt_;
  StereoRenderer renderer_;
  SimScene scene_;
  uint64_t index_ = 0;
};

}  // namespace sg::sim
