// Stereo frame sources: the one interface every camera backend implements
// (sim, files, v4l2, libcamera). A source delivers synchronised left/right pairs.
#pragma once

#include <opencv2/core.hpp>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

namespace sg::camera {

struct StereoFrame {
  cv::Mat left;  // 8-bit, grey or BGR
  cv::Mat right;
  int64_t t_left_ns = 0;  // sensor (or render) timestamps
  int64_t t_right_ns = 0;
  uint64_t index = 0;  // running frame number from the source
};

class StereoSource {
 public:
  virtual ~StereoSource() = default;
  // Next pair, waiting at most `timeout`. std::nullopt on timeout or end of stream;
  // throws std::runtime_error (one line: what and where) when the device fails.
  virtual std::optional<StereoFrame> next(std::chrono::milliseconds timeout) = 0;
  // Human-readable description ("sim seed=7", "v4l2 /dev/video0 side-by-side", ...).
  virtual std::string describe() const = 0;
};

}  // namespace sg::camera
