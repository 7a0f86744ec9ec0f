// `v4l2` backend: USB stereo cameras through OpenCV's VideoCapture (V4L2 API).
//   layout pair:         two devices (camera.left, camera.right: "/dev/video0" or an index)
//   layout side_by_side: one device whose frames hold left | right (common USB stereo modules)
// Both devices are grabbed first and decoded after, so the pair is as close in time as the
// devices allow; the buffer timestamps are checked against camera.max_skew_s.
#pragma once

#include "camera/camera_config.hpp"
#include "camera/stereo_source.hpp"

#include <opencv2/videoio.hpp>

namespace sg::camera {

class V4l2Source final : public StereoSource {
 public:
  // Throws std::runtime_error naming the device that cannot be opened.
  explicit V4l2Source(const CameraConfig& config);

  std::optional<StereoFrame> next(std::chrono::milliseconds timeout) override;
  std::string describe() const override;
  uint64_t skew_warnings() const { return skew_warnings_; }

 private:
  void open(cv::VideoCapture& cap, const std::string& device, int width) const;

  CameraConfig config_;
  cv::VideoCapture left_;
  cv::VideoCapture right_;
  uint64_t index_ = 0;
  uint64_t skew_warnings_ = 0;
};

}  // namespace sg::camera
