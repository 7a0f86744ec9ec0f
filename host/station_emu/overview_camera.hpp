// The instrument's overview camera: a pinhole camera with the TS16's field of view
// (15.5 x 11.7 deg at 640 x 480 by default), fixed to the telescope at an offset from its
// axes, rendered from where the telescope points by EmuRenderer (host/sim's ray caster cut down
// to one view of station-emu's scene).
#pragma once

#include <opencv2/core.hpp>

#include <memory>

#include "emu_renderer.hpp"
#include "emu_scene.hpp"

namespace sg::station_emu {

// The camera matrix of the spec: fx = (w / 2) / tan(fov_h / 2), fy likewise, centre in the
// middle of the image.
cv::Matx33d overview_camera_matrix(const CameraSpec& spec);

class OverviewCamera {
 public:
  explicit OverviewCamera(const EmuScene& scene);
  // The image (8-bit BGR) at time t with the telescope at (hz, v); `frame` varies the noise.
  cv::Mat render(double t, double hz, double v, uint64_t frame) const;
  const CameraSpec& spec() const { return scene_.config().camera; }

 private:
  const EmuScene& scene_;
  std::unique_ptr<EmuRenderer> renderer_;
};

}  // namespace sg::station_emu
