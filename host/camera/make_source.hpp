// The camera factory: a StereoSource from a CameraConfig.
//
//   auto cfg = sg::camera::load_camera_config("cell.yaml");
//   auto src = sg::camera::make_source(cfg);             // files, v4l2, libcamera
//   auto src = sg::camera::make_source(cfg, {{"sim", make_sim}});  // plus backends of a caller
#pragma once

#include "camera/camera_config.hpp"
#include "camera/stereo_source.hpp"

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace sg::camera {

using SourceMaker = std::function<std::unique_ptr<StereoSource>(const CameraConfig&)>;
using ExtraBackends = std::map<std::string, SourceMaker>;

// Throws std::runtime_error naming the backend when it is unknown, or whatever the backend's
// constructor throws (missing device, missing folder, ...). `extra` entries take precedence.
std::unique_ptr<StereoSource> make_source(const CameraConfig& config,
                                          const ExtraBackends& extra = {});

// The built-in backend names, for messages and --help.
std::vector<std::string> builtin_backends();

}  // namespace sg::camera
