// `libcamera` backend: CSI cameras on a Raspberry Pi (or any libcamera-supported sensor).
//   layout pair:         two cameras (camera.left / camera.right: a libcamera id or an index in
//                        the list `stereograsp camera list` prints); frames are paired by sensor
//                        timestamp (FramePairer), with a warning when the skew exceeds max_skew_s
//   layout side_by_side: one stereo module delivering left | right in one frame
// camera.width/height/fps/exposure_s/analogue_gain are applied as stream size, FrameDurationLimits,
// ExposureTime and AnalogueGain (0 = automatic).
#pragma once

#include "camera/camera_config.hpp"
#include "camera/stereo_source.hpp"

#include <memory>
#include <vector>

namespace sg::camera {

struct CameraInfo {
  std::string id;
  std::string model;     // sensor name, "" when unknown
  std::string location;  // front / back / external, "" when unknown
};

// The cameras libcamera sees right now (starts and stops a camera manager).
std::vector<CameraInfo> list_libcamera_cameras();

// "camera libcamera: camera 'X' (left) not found; cameras found: none" — or the found list.
std::string missing_camera_message(const std::string& wanted, const std::string& role,
                                   const std::vector<CameraInfo>& found);

// Index of the configured camera in `found`: an exact id, else a decimal index; -1 when missing.
int find_camera(const std::string& wanted, const std::vector<CameraInfo>& found);

// With layout pair: the one-line error when camera.left and camera.right select the same camera
// of `found` (by id or by index, in either spelling); "" when they do not.
std::string same_camera_message(const CameraConfig& config, const std::vector<CameraInfo>& found);

class LibcameraSource final : public StereoSource {
 public:
  // Throws std::runtime_error: configured cameras missing (with the list found), camera busy,
  // or a configuration the sensor cannot deliver.
  explicit LibcameraSource(const CameraConfig& config);
  ~LibcameraSource() override;
  LibcameraSource(const LibcameraSource&) = delete;
  LibcameraSource& operator=(const LibcameraSource&) = delete;

  std::optional<StereoFrame> next(std::chrono::milliseconds timeout) override;
  std::string describe() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sg::camera
