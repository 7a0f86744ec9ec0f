#include "camera/files_source.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

namespace sg::camera {
namespace fs = std::filesystem;

namespace {

bool is_image(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  static const std::set<std::string> kExt = {".png", ".jpg", ".jpeg", ".bmp",
                                             ".pgm", ".ppm", ".tif",  ".tiff"};
  return kExt.count(e) > 0;
}

cv::Mat to_output(const cv::Mat& in, bool grey) {
  if (!grey) {
    if (in.channels() == 1) {
      cv::Mat bgr;
      cv::cvtColor(in, bgr, cv::COLOR_GRAY2BGR);
      return bgr;
    }
    return in;
  }
  if (in.channels() == 1) return in;
  cv::Mat g;
  cv::cvtColor(in, g, in.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}

cv::Mat fit_size(const cv::Mat& in, int width, int height) {
  if (width <= 0 || (in.cols == width && in.rows == height)) return in;
  cv::Mat out;
  cv::resize(in, out, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace

std::pair<cv::Mat, cv::Mat> split_side_by_side(const cv::Mat& frame) {
  if (frame.empty() || frame.cols % 2 != 0)
    throw std::runtime_error("side-by-side frame must have an even, non-zero width, got " +
                             std::to_string(frame.cols));
  const int w = frame.cols / 2;
  return {frame(cv::Rect(0, 0, w, frame.rows)), frame(cv::Rect(w, 0, w, frame.rows))};
}

FilesSource::FilesSource(const CameraConfig& config) : config_(config) {
  const fs::path path = config.path;
  if (!fs::exists(path))
    throw std::runtime_error("camera files: no such file or folder: " + path.string());
  if (fs::is_directory(path)) {
    const std::string lp = config.left.empty() ? "left" : config.left;
    const std::string rp = config.right.empty() ? "right" : config.right;
    std::map<std::string, fs::path> lefts, rights;
    for (const auto& e : fs::directory_iterator(path)) {
      if (!e.is_regular_file() || !is_image(e.path())) continue;
      const std::string name = e.path().filename().string();
      if (name.rfind(lp, 0) == 0)
        lefts[name.substr(lp.size())] = e.path();
      else if (name.rfind(rp, 0) == 0)
        rights[name.substr(rp.size())] = e.path();
    }
    for (const auto& [suffix, l] : lefts)
      if (auto r = rights.find(suffix); r != rights.end()) pairs_.emplace_back(l, r->second);
    if (pairs_.empty())
      throw std::runtime_error("camera files: no image pairs in " + path.string() +
                               ": the folder needs '" + lp + "<name>' and '" + rp +
                               "<name>' images with the same <name> (camera.left / camera.right "
                               "set the prefixes, default left / right), e.g. " +
                               lp + "0001.png + " + rp + "0001.png");
  } else {
    video_.open(path.string());
    if (!video_.isOpened())
      throw std::runtime_error("camera files: cannot open video " + path.string() +
                               " (not a folder of pairs either)");
  }
}

std::string FilesSource::describe() const {
  if (!pairs_.empty())
    return "files " + config_.path + " (" + std::to_string(pairs_.size()) + " pairs)";
  return "files " + config_.path + " side-by-side video";
}

std::optional<StereoFrame> FilesSource::next(std::chrono::milliseconds /*timeout*/) {
  return pairs_.empty() ? next_video_frame() : next_pair();
}

std::optional<StereoFrame> FilesSource::next_pair() {
  if (cursor_ >= pairs_.size()) {
    if (!config_.loop) return std::nullopt;
    cursor_ = 0;
  }
  const auto& [lp, rp] = pairs_[cursor_++];
  const int flags = config_.grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR;
  cv::Mat l = cv::imread(lp.string(), flags);
  cv::Mat r = cv::imread(rp.string(), flags);
  if (l.empty()) throw std::runtime_error("camera files: cannot read image " + lp.string());
  if (r.empty()) throw std::runtime_error("camera files: cannot read image " + rp.string());
  if (l.size() != r.size())
    throw std::runtime_error("camera files: " + lp.filename().string() + " and " +
                             rp.filename().string() + " differ in size");
  StereoFrame f;
  f.left = fit_size(l, config_.width, config_.height);
  f.right = fit_size(r, config_.width, config_.height);
  f.index = index_++;
  f.t_left_ns = f.t_right_ns =
      static_cast<int64_t>(std::llround(static_cast<double>(f.index) * 1e9 / config_.fps));
  return f;
}

std::optional<StereoFrame> FilesSource::next_video_frame() {
  cv::Mat frame;
  if (!video_.read(frame) || frame.empty()) {
    if (!config_.loop || index_ == 0) return std::nullopt;
    video_.set(cv::CAP_PROP_POS_FRAMES, 0);
    if (!video_.read(frame) || frame.empty()) return std::nullopt;
  }
  const double ms = video_.get(cv::CAP_PROP_POS_MSEC);
  auto [l, r] = split_side_by_side(frame);
  StereoFrame f;
  f.left = fit_size(to_output(l, config_.grey), config_.width, config_.height).clone();
  f.right = fit_size(to_output(r, config_.grey), config_.width, config_.height).clone();
  f.index = index_++;
  const double t = ms > 0 ? ms * 1e6 : static_cast<double>(f.index) * 1e9 / config_.fps;
  f.t_left_ns = f.t_right_ns = static_cast<int64_t>(std::llround(t));
  return f;
}

}  // namespace sg::camera
