#include "sim/sim_camera_backend.hpp"

#include <algorithm>
#include <memory>

#include "sim/demo_cell.hpp"
#include "sim/sim_stereo_source.hpp"
#include "sim/textures.hpp"

namespace sg::sim {

camera::SourceMaker sim_camera_backend(const calib::StereoCalibration& calib,
                                       const cv::Affine3d& T_base_cam, long max_frames) {
  return [calib, T_base_cam, max_frames](const camera::CameraConfig& c) {
    auto textures = std::make_shared<const TextureSet>();
    DemoCell cell = demo_cell();
    cell.rig = calib;
    cell.T_base_cam = T_base_cam;
    SimScene scene = demo_scene(cell, *textures, static_cast<uint64_t>(c.seed));
    SimSourceOptions o;
    o.max_frames = static_cast<uint64_t>(std::max(0L, max_frames));
    return std::make_unique<SimStereoSource>(calib, textures, std::move(scene), o);
  };
}

}  // namespace sg::sim
