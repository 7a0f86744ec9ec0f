// Photographic textures for the renderer, with a mip pyramid for alias-free sampling.
#pragma once

#include <opencv2/core.hpp>

#include <map>
#include <string>
#include <vector>

namespace sg::sim {

class TextureSet {
 public:
  // Loads every *.jpg / *.png in `folder` (name = file stem). An empty folder name means the
  // project's tools/assets/textures (or $SG_TEXTURE_DIR when set). Throws std::runtime_error
  // when the folder holds no readable image.
  explicit TextureSet(const std::string& folder = "");

  std::vector<std::string> names() const;
  bool has(const std::string& name) const { return tex_.count(name) != 0; }

  // BGR colour (0..1) at texture coordinates (u, v) in texels of level 0, wrapped (repeating),
  // filtered for a footprint of `texels_per_px` level-0 texels per pixel (trilinear).
  cv::Vec3f sample(const std::string& name, double u, double v, double texels_per_px) const;

 private:
  struct Mip {
    std::vector<cv::Mat> levels;  // CV_32FC3, level 0 full resolution
  };
  const Mip& get(const std::string& name) const;
  std::map<std::string, Mip> tex_;
};

}  // namespace sg::sim
