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
  const cv::Mat K(overview_camera_matrix(s));
  const cv::Mat D = cv::Mat::zeros(1, 5, CV_64F);
  // host/sim renders stereo pairs; the overview camera is the left view (the right one is a
  // copy 1 cm beside it and is not used).
  const cv::Mat R = cv::Mat::eye(3, 3, CV_64F);
  const cv::Mat T = (cv::Mat_<double>(3, 1) << -0.01, 0, 0);
  const calib::StereoCalibration rig =
      calib::make_stereo_calibration(cv::Size(s.width, s.height), K, D, K, D, R, T);
  auto textures = std::make_shared<sim::TextureSet>();
  for (const std::string& t :
       {scene.config().target_texture, std::string("home"), std::string("starry_night")}) {
    if (!textures->has(t)) {
      std::string known;
      for (const std::string& n : textures->names()) known += (known.empty() ? "" : ", ") + n;
      throw std::runtime_error("scene: texture '" + t + "' not found (known: " + known + ")");
    }
  }
  renderer_ = std::make_unique<sim::StereoRenderer>(rig, textures);
}

cv::Mat OverviewCamera::render(double t, double hz, double v, uint64_t frame) const {
  return renderer_->render(scene_.seen_from_camera(t, hz, v), frame, 1).left;
}

}  // namespace sg::station_emu
