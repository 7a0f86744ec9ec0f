// Photographic textures for the renderer, with a mip pyramid for alias-free sampling.
#pragma once

#include <opencv2/core.hpp>

#include <map>
#include <string>
#include <vector>

namespace sg::sim {

class TextureSet {
 public:
  // Loads every *.jpg / *.png in `folder` (name = file stem). An empty folder name means
  // default_texture_dir(). Throws std::runtime_error when the folder holds no readable image.
  explicit TextureSet(const std::string& folder = "");

  std::vector<std::string> names() const;
  bool has(const std::string& name) const { return tex_.count(name) != 0; }
  const std::string& folder() const { return dir_; }
  // Throws std::invalid_argument naming the texture, the folder and the known names when
  // `name` is not one of them (sample() throws the same).
  void require(const std::string& name) const;
  // The mip pyramid of `name` (CV_32FC3, level 0 full resolution, then cv::pyrDown), for a
  // renderer that resolves its textures once per frame. Throws as require().
  const std::vector<cv::Mat>& levels(const std::string& name) const { return get(name).levels; }

  // BGR colour (0..1) at texture coordinates (u, v) in texels of level 0, wrapped (repeating),
  // filtered for a footprint of `texels_per_px` level-0 texels per pixel (trilinear).
  cv::Vec3f sample(const std::string& name, double u, double v, double texels_per_px) const;

 private:
  struct Mip {
    std::vector<cv::Mat> levels;  // CV_32FC3, level 0 full resolution
  };
  const Mip& get(const std::string& name) const;
  std::map<std::string, Mip> tex_;
  std::string dir_;
};

// Where the textures are: $SG_TEXTURE_DIR when set, else share/stereograsp/textures of the
// program's prefix (<dir of the executable>/../share/stereograsp/textures; the build tree has the
// same layout). Throws std::runtime_error naming the folder it looked for.
std::string default_texture_dir();

}  // namespace sg::sim
