// The camera file of the tracking loop (`--camera CONFIG`): where the frames come from and how
// pixels become angles. YAML (OpenCV FileStorage); `stereograsp station calibrate-camera`
// writes it, or it is written by hand from the instrument's data sheet:
//
//   %YAML:1.0
//   socket: "/tmp/station-cam.sock"        # station-emu --camera-socket (relative: to the file)
//   image_size: [ 640, 480 ]
//   nominal: { fov_h_deg: 15.5, fov_v_deg: 11.7, offset_m: [ 0.0, -0.045, 0.0 ] }   # or:
//   exact: { camera_matrix: !!opencv-matrix ..., distortion: ..., rotation: ..., offset_m: [...] }
//   linear: { rad_per_px: 4.25e-4, k_h_px: 0.0, k_v_px: 10.4, centre_px: [ 319.5, 239.5 ] }
//
// The exact model is used when present (from `exact`, else `nominal`); `linear` alone gives
// eqs. 7-8.
#pragma once

#include <optional>
#include <string>

#include "track/camera_calibration.hpp"
#include "track/pixel_angles.hpp"

namespace sg::track {

struct CameraConfig {
  std::string socket;
  cv::Size image_size{640, 480};
  std::optional<ExactCameraModel> exact;
  std::optional<LinearCameraModel> linear;
};

// Throws std::runtime_error naming the file and the key.
CameraConfig load_camera_config(const std::string& path);
// Writes the config with the fits' residuals and standard deviations beside the models.
void save_camera_config(const std::string& path, const CameraConfig& config,
                        const LinearFit* linear_fit = nullptr, const ExactFit* exact_fit = nullptr,
                        double distance_m = 0);

// The angles to add to the pointing (hz, v) to aim at `pixel`, the target at slope distance
// s (m; 0: unknown, at infinity): the exact model if the config has one, else eqs. 7-8.
std::optional<PointingOffset> pixel_offset(const CameraConfig& config, double hz, double v,
                                           const cv::Point2d& pixel, double s);

}  // namespace sg::track
