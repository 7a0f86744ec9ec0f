#include "sim/sim_stereo_source.hpp"

#include <thread>

namespace sg::sim {

SimStereoSource::SimStereoSource(const calib::StereoCalibration& calib,
                                 std::shared_ptr<const TextureSet> textures, SimScene scene,
                                 SimSourceOptions options)
    : opt_(options), renderer_(calib, std::move(textures)), scene_(std::move(scene)) {}

std::optional<camera::StereoFrame> SimStereoSource::next(std::chrono::milliseconds timeout) {
  if (opt_.max_frames > 0 && index_ >= opt_.max_frames) {
    std::this_thread::sleep_for(timeout);
    return std::nullopt;
  }
  RenderedPair p = renderer_.render(scene_, index_, opt_.supersample);
  camera::StereoFrame f;
  f.left = std::move(p.left);
  f.right = std::move(p.right);
  f.index = index_++;
  f.t_left_ns = f.t_right_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::steady_clock::now().time_since_epoch())
                                   .count();
  return f;
}

std::string SimStereoSource::describe() const {
  return "sim seed=" + std::to_string(scene_.seed) + " " +
         std::to_string(renderer_.calibration().image_size.width) + "x" +
         std::to_string(renderer_.calibration().image_size.height);
}

}  // namespace sg::sim
