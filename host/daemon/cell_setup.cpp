#include "daemon/cell_setup.hpp"

#include <algorithm>
#include <cstdio>
#include "arm/arm_yaml.hpp"
#include "calib/stereo_calibration.hpp"
#include "camera/make_source.hpp"

#include "calib/hand_eye_file.hpp"
#include "locate/model_views.hpp"
#include "locate/workpiece_model.hpp"

namespace sg::daemon {
namespace {

// A model taught with views that stop short of what this camera sees finds the steep parts
// badly (BENCHMARKS.md "Model views"): say so once, with the command that fixes it.
void check_model_views(const locate::WorkpieceModel& model, const calib::StereoCalibration& calib,
                       const cv::Affine3d& T_base_cam, const CellConfig& cfg, CellDeps& d) {
  if (!model.views_known) return;  // an older model file: its views are not recorded
  double view = 0;
  try {
    view = locate::max_view_angle_deg(calib, T_base_cam, cfg.locate.z_max);
  } catch (const std::invalid_argument&) {
    return;  // the camera does not look down at the base's XY plane: no table to reason about
  }
  if (locate::views_cover(model.view_tilts_deg, view)) return;
  double have = 0;
  for (double t : model.view_tilts_deg) have = std::max(have, t);
  char line[400];
  std::snprintf(line, sizeof line,
                "model %s: its views reach %.0f deg, the camera sees the table up to %.1f deg "
                "off the normal: teach it again with `stereograsp model create ... "
                "--calibration %s --handeye %s`",
                cfg.model.c_str(), have, view, cfg.calibration.c_str(), cfg.handeye.c_str());
  d.setup_warnings.emplace_back(line);
}

}  // namespace

CellDeps load_cell(const CellConfig& cfg, const std::string& link_port,
                   const BackendFactory& extra_backends) {
  CellDeps d;
  const calib::StereoCalibration calib = calib::load_stereo_calibration(cfg.calibration);
  const calib::HandEyeFile he = calib::load_hand_eye(cfg.handeye);
  locate::WorkpieceModel model = locate::load_model(cfg.model);
  check_model_views(model, calib, he.T_base_cam, cfg, d);
  d.arm = arm::load_arm_yaml(cfg.arm_file);
  d.T_base_cam = he.T_base_cam;
  d.K1 = calib.K1;
  d.D1 = calib.D1;
  try {
    d.locator =
        std::make_unique<locate::Locator>(std::move(model), calib, he.T_base_cam, cfg.locate);
  } catch (const std::exception& e) {
    throw std::runtime_error(cfg.model + " with " + cfg.calibration + ": " + e.what());
  }
  d.link_port = link_port;
  const std::filesystem::path dir = std::filesystem::absolute(cfg.file).parent_path();
  d.load_locator = [calib, T = he.T_base_cam, opts = cfg.locate, models = cfg.models,
                    dir](const std::string& name) {
    std::string path;
    if (auto it = models.find(name); it != models.end()) {
      path = it->second;
    } else {
      const std::filesystem::path p(name);
      path = (p.is_absolute() ? p : dir / p).lexically_normal().string();
      if (!std::filesystem::is_regular_file(path)) {
        std::string known;
        for (const auto& [k, v] : models) known += (known.empty() ? "" : ", ") + k;
        throw std::runtime_error("model " + name + ": not a key of models: (" +
                                 (known.empty() ? "none" : known) + ") and no such file " + path);
      }
    }
    try {
      return std::make_unique<locate::Locator>(locate::load_model(path), calib, T, opts);
    } catch (const std::exception& e) {
      throw std::runtime_error("model " + name + " (" + path + "): " + e.what());
    }
  };

  const camera::CameraConfig cam = cfg.camera;
  const camera::ExtraBackends extra =
      extra_backends ? extra_backends(calib, he.T_base_cam, cfg) : camera::ExtraBackends{};
  d.open_camera = [cam, extra]() { return camera::make_source(cam, extra); };
  return d;
}

}  // namespace sg::daemon
