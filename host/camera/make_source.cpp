#include "camera/make_source.hpp"

#include "camera/files_source.hpp"
#include "camera/libcamera_source.hpp"
#include "camera/v4l2_source.hpp"

#include <stdexcept>

namespace sg::camera {

std::vector<std::string> builtin_backends() {
  return {"files", "v4l2", "libcamera"};
}

std::unique_ptr<StereoSource> make_source(const CameraConfig& config, const ExtraBackends& extra) {
  if (auto it = extra.find(config.backend); it != extra.end()) return it->second(config);
  if (config.backend == "files") return std::make_unique<FilesSource>(config);
  if (config.backend == "v4l2") return std::make_unique<V4l2Source>(config);
  if (config.backend == "libcamera") return std::make_unique<LibcameraSource>(config);
  std::string known;
  for (const auto& b : builtin_backends()) known += (known.empty() ? "" : ", ") + b;
  for (const auto& [name, maker] : extra) known += ", " + name;
  throw std::runtime_error("camera: backend '" + config.backend + "' unknown (available: " + known +
                           ")");
}

}  // namespace sg::camera
