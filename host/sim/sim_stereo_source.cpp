#include "sim/sim_stereo_source.hpp"

namespace sg::sim {

SimStereoSource::SimStereoSource(const calib::StereoCalibration& calib, SimSourceOptions options)
    : opt_(std::move(options)),
      textures_(std::make_shared<const TextureSet>(opt_.texture_dir)),
      renderer_(calib, textures_),
      scene_(generate_scene(calib, *textures_, opt_.scene, opt_.seed)) {}

std::optional<camera::StereoFrame> SimStereoSource::next(std::chrono::milliseconds /*timeout*/) {
  if (opt_.max_frames > 0 && index_ >= opt_.max_frames) return std::nullopt;
  if (opt_.new_scene_every > 0 && index_ > 0 &&
      index_ % static_cast<uint64_t>(opt_.new_scene_every) == 0)
    scene_ = generate_scene(renderer_.calibration(), *textures_, opt_.scene,
                            opt_.seed + index_ / static_cast<uint64_t>(opt_.new_scene_every));
  const RenderedPair p = renderer_.render(scene_, index_, opt_.supersample);
  camera::StereoFrame f;
  f.left = p.left;
  f.right = p.right;
  f.t_left_ns = f.t_right_ns = static_cast<int64_t>(index_) * opt_.frame_period_ns;
  f.index = index_++;
  return f;
}

std::string SimStereoSource::describe() const {
  return "sim seed=" + std::to_string(opt_.seed) + " " +
         std::to_string(renderer_.calibration().image_size.width) + "x" +
         std::to_string(renderer_.calibration().image_size.height);
}

}  // namespace sg::sim
