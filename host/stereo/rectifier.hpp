// Rectification of a calibrated pair: after it, a scene point lies on the same row in both
// images and x_right = x_left - disparity (CALIB_ZERO_DISPARITY: equal principal points).
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "calib/stereo_calibration.hpp"

namespace sg::stereo {

struct RectifiedPair {
  cv::Mat left, right;  // same type as the input images, rectified
};

class Rectifier {
 public:
  // Precomputes the remap tables (cv::initUndistortRectifyMap) for both cameras.
  explicit Rectifier(const calib::StereoCalibration& calib);

  // Rectifies a raw pair. Throws std::invalid_argument when the image sizes differ from the
  // calibration's image size.
  RectifiedPair rectify(const cv::Mat& left, const cv::Mat& right) const;

  enum class Camera { left, right };
  // One raw 8-bit BGR or grey image -> rectified CV_8UC1 (grey first: a third of the remap).
  // With `area`, only that rectangle is filled (clipped to the image; the rest 0): where a
  // tracked part is.
  cv::Mat rectify_grey(Camera camera, const cv::Mat& image) const;
  cv::Mat rectify_grey(Camera camera, const cv::Mat& image, const cv::Rect& area) const;

  // Raw (distorted) pixel coordinates -> rectified pixel coordinates, and back.
  std::vector<cv::Point2f> rectify_left_points(const std::vector<cv::Point2f>& raw) const;
  std::vector<cv::Point2f> rectify_right_points(const std::vector<cv::Point2f>& raw) const;
  std::vector<cv::Point2f> unrectify_left_points(const std::vector<cv::Point2f>& rect) const;

  const calib::StereoCalibration& calibration() const { return calib_; }

 private:
  calib::StereoCalibration calib_;
  cv::Mat map1l_, map2l_, map1r_, map2r_;
};

}  // namespace sg::stereo
