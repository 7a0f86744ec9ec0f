// `files` backend: stereo pairs from disk.
//   * a folder of pairs: <left><suffix> and <right><suffix> image files with the same suffix
//     (prefixes from camera.left / camera.right, default "left" / "right"; e.g. left01.jpg +
//     right01.jpg), delivered in name order;
//   * a side-by-side video (camera.path is a file): each frame split into left | right halves.
// Timestamps: the video's own, or index / fps for a folder.
#pragma once

#include "camera/camera_config.hpp"
#include "camera/stereo_source.hpp"

#include <opencv2/videoio.hpp>

#include <filesystem>
#include <utility>
#include <vector>

namespace sg::camera {

class FilesSource final : public StereoSource {
 public:
  // Throws std::runtime_error naming the path when there is nothing to read.
  explicit FilesSource(const CameraConfig& config);

  std::optional<StereoFrame> next(std::chrono::milliseconds timeout) override;
  std::string describe() const override;

  std::size_t pair_count() const { return pairs_.size(); }  // 0 for a video

 private:
  std::optional<StereoFrame> next_pair();
  std::optional<StereoFrame> next_video_frame();

  CameraConfig config_;
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> pairs_;
  cv::VideoCapture video_;
  uint64_t index_ = 0;
  uint64_t cursor_ = 0;
};

// Splits a side-by-side frame into its halves (views, no copy). Throws on an odd or empty width.
std::pair<cv::Mat, cv::Mat> split_side_by_side(const cv::Mat& frame);

}  // namespace sg::camera
