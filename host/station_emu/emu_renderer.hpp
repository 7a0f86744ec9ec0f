// The overview camera's renderer: host/sim's ray caster cut down to what station-emu shows, one
// view, fast enough for a tracking loop at camera rate.
//
// It draws the same scene the same way as sim::StereoRenderer's left view at one ray per pixel
// (boxes, the textured table plane, the distant background wall; Lambertian shading, trilinear
// mip-mapped textures, then the same blur and Gaussian noise from the same seed), for a pinhole
// camera without distortion, so the image agrees with host/sim's to float rounding
// (tests/station: EmuRenderer.MatchesHostSimRenderer). What makes it cheaper:
//   - one view (sim renders a stereo pair; the emulator used only the left image);
//   - per-pixel rays precomputed once (a warp map: pixel -> unit ray in the camera frame);
//   - boxes tested only inside the rectangle their corners project to (the region of interest);
//   - textures resolved once per frame, not looked up by name per sample, and wrapped without
//     integer division.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "sim/scene.hpp"

namespace sg::station_emu {

class EmuRenderer {
 public:
  // A pinhole camera K (no distortion) of `size`, with the textures of sim::TextureSet(folder)
  // (empty: sim::default_texture_dir()). Throws std::runtime_error when the folder holds no
  // readable image; rendering a scene that names an unknown texture throws
  // std::invalid_argument naming it.
  EmuRenderer(const cv::Matx33d& K, cv::Size size, const std::string& folder = "");

  bool has(const std::string& texture) const;
  std::vector<std::string> textures() const;

  // The scene (poses in the camera frame, OpenCV axes) as an 8-bit BGR image; `frame` varies
  // the noise as in sim::StereoRenderer::render (left view).
  cv::Mat render(const sim::SimScene& scene, uint64_t frame) const;

  // The image before blur and noise (CV_32FC3, 0..1): for comparisons.
  cv::Mat render_linear(const sim::SimScene& scene) const;

  struct Mip {
    std::vector<cv::Mat> levels;  // CV_32FC3, level 0 full resolution, then cv::pyrDown
  };

 private:
  cv::Matx33d K_;
  cv::Size size_;
  cv::Mat rays_;  // CV_64FC3: unit ray per pixel (camera frame)
  std::vector<std::pair<std::string, Mip>> tex_;
  const Mip* find(const std::string& name) const;
};

}  // namespace sg::station_emu
