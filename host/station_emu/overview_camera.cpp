#include "overview_camera.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace sg::station_emu {

cv::Matx33d overview_camera_matrix(const CameraSpec& s) {
  const double deg = std::numbers::pi / 180.0;
  const double fx = 0.5 * s.width / std::tan(0.5 * s.fov_h_deg * deg);
  const double fy = 0.5 * s.height / std::tan(0.5 * s.fov_v_deg * deg);
  return {fx, 0, 0.5 * (s.width - 1), 0, fy, 0.5 * (s.height - 1), 0, 0, 1};
}

OverviewCamera::OverviewCamera(const EmuScene& scene) : scene_(scene) {
  const CameraSpec& s = scene.config().camera;
  renderer_ = std::make_unique<EmuRenderer>(overview_camera_matrix(s), cv::Size(s.width, s.height));
  for (const std::string& t :
       {scene.config().target_texture, std::string("home"), std::string("starry_night")}) {
    if (!renderer_->has(t)) {
      std::string known;
      for (const std::string& n : renderer_->textures()) known += (known.empty() ? "" : ", ") + n;
      throw std::runtime_error("scene: texture '" + t + "' not found (known: " + known + ")");
    }
  }
}

cv::Mat OverviewCamera::render(double t, double hz, double v, uint64_t frame) const {
  return renderer_->render(scene_.seen_from_camera(t, hz, v), frame);
}

}  // namespace sg::station_emu
