#include "camera/v4l2_source.hpp"

#include "camera/files_source.hpp"

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace sg::camera {
namespace {

bool all_digits(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// The driver's buffer timestamp when the backend reports one, else the time of the grab.
int64_t stamp_ns(cv::VideoCapture& cap, int64_t fallback) {
  const double ms = cap.get(cv::CAP_PROP_POS_MSEC);
  return ms > 0 ? static_cast<int64_t>(std::llround(ms * 1e6)) : fallback;
}

cv::Mat finish(const cv::Mat& in, bool grey) {
  if (grey && in.channels() != 1) {
    cv::Mat g;
    cv::cvtColor(in, g, cv::COLOR_BGR2GRAY);
    return g;
  }
  return in.clone();
}

}  // namespace

V4l2Source::V4l2Source(const CameraConfig& config) : config_(config) {
  validate(config_, "camera v4l2");
  const bool sbs = config_.layout == Layout::side_by_side;
  open(left_, config_.left, sbs ? 2 * config_.width : config_.width);
  if (!sbs) open(right_, config_.right, config_.width);
}

void V4l2Source::open(cv::VideoCapture& cap, const std::string& device, int width) const {
  const bool ok = all_digits(device) ? cap.open(std::stoi(device), cv::CAP_V4L2)
                                     : cap.open(device, cv::CAP_V4L2);
  if (!ok || !cap.isOpened())
    throw std::runtime_error("camera v4l2: cannot open device '" + device +
                             "' (missing, busy or not a capture device)");
  if (width > 0) {
    cap.set(cv::CAP_PROP_FRAME_WIDTH, width);
    cap.set(cv::CAP_PROP_FRAME_HEIGHT, config_.height);
  }
  cap.set(cv::CAP_PROP_FPS, config_.fps);
  cap.set(cv::CAP_PROP_BUFFERSIZE, 1);
  if (config_.exposure_s > 0) {
    cap.set(cv::CAP_PROP_AUTO_EXPOSURE, 1);  // V4L2_EXPOSURE_MANUAL
    cap.set(cv::CAP_PROP_EXPOSURE,
            config_.exposure_s * 1e4);  // V4L2 exposure_absolute: 100 us units
  }
  if (config_.analogue_gain > 0) cap.set(cv::CAP_PROP_GAIN, config_.analogue_gain);
}

std::string V4l2Source::describe() const {
  if (config_.layout == Layout::side_by_side) return "v4l2 " + config_.left + " side-by-side";
  return "v4l2 " + config_.left + " + " + config_.right;
}

std::optional<StereoFrame> V4l2Source::next(
    std::chrono::milliseconds /*timeout: V4L2 reads block per frame*/) {
  StereoFrame f;
  if (config_.layout == Layout::side_by_side) {
    if (!left_.grab())
      throw std::runtime_error("camera v4l2: device '" + config_.left +
                               "' stopped delivering frames");
    f.t_left_ns = f.t_right_ns = stamp_ns(left_, now_ns());
    cv::Mat frame;
    if (!left_.retrieve(frame) || frame.empty())
      throw std::runtime_error("camera v4l2: device '" + config_.left +
                               "' delivered an empty frame");
    auto [l, r] = split_side_by_side(frame);
    f.left = finish(l, config_.grey);
    f.right = finish(r, config_.grey);
  } else {
    if (!left_.grab())
      throw std::runtime_error("camera v4l2: device '" + config_.left +
                               "' stopped delivering frames");
    const int64_t tl = now_ns();
    if (!right_.grab())
      throw std::runtime_error("camera v4l2: device '" + config_.right +
                               "' stopped delivering frames");
    const int64_t tr = now_ns();
    f.t_left_ns = stamp_ns(left_, tl);
    f.t_right_ns = stamp_ns(right_, tr);
    cv::Mat l, r;
    if (!left_.retrieve(l) || l.empty())
      throw std::runtime_error("camera v4l2: device '" + config_.left +
                               "' delivered an empty frame");
    if (!right_.retrieve(r) || r.empty())
      throw std::runtime_error("camera v4l2: device '" + config_.right +
                               "' delivered an empty frame");
    f.left = finish(l, config_.grey);
    f.right = finish(r, config_.grey);
    const double skew = std::abs(static_cast<double>(f.t_left_ns - f.t_right_ns)) * 1e-9;
    if (skew > config_.max_skew_s && skew_warnings_++ % 100 == 0)
      std::fprintf(stderr, "camera v4l2: warning: pair %llu skew %.1f ms > max_skew_s %.1f ms\n",
                   static_cast<unsigned long long>(index_), skew * 1e3, config_.max_skew_s * 1e3);
  }
  f.index = index_++;
  return f;
}

}  // namespace sg::camera
