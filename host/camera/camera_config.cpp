#include "camera/camera_config.hpp"

#include <stdexcept>

namespace sg::camera {
namespace {

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::runtime_error(where + ": camera." + what);
}

template <typename T>
void read_number(const cv::FileNode& node, const char* key, T& out, const std::string& where) {
  const cv::FileNode n = node[key];
  if (n.empty() || n.isNone()) return;
  if (!n.isInt() && !n.isReal()) fail(where, std::string(key) + " must be a number");
  if constexpr (std::is_integral_v<T>) {
    if (!n.isInt()) fail(where, std::string(key) + " must be an integer");
    out = static_cast<T>(static_cast<int>(n));
  } else {
    out = static_cast<T>(static_cast<double>(n));
  }
}

void read_string(const cv::FileNode& node, const char* key, std::string& out,
                 const std::string& where) {
  const cv::FileNode n = node[key];
  if (n.empty() || n.isNone()) return;
  if (n.isString()) {
    out = static_cast<std::string>(n);
  } else if (n.isInt()) {  // a V4L2 device given as its index
    out = std::to_string(static_cast<int>(n));
  } else {
    fail(where, std::string(key) + " must be a string");
  }
}

void read_bool(const cv::FileNode& node, const char* key, bool& out, const std::string& where) {
  const cv::FileNode n = node[key];
  if (n.empty() || n.isNone()) return;
  if (n.isInt()) {
    out = static_cast<int>(n) != 0;
    return;
  }
  if (n.isString()) {
    const std::string s = n;
    if (s == "true" || s == "yes" || s == "on") {
      out = true;
      return;
    }
    if (s == "false" || s == "no" || s == "off") {
      out = false;
      return;
    }
  }
  fail(where, std::string(key) + " must be true or false");
}

}  // namespace

const char* to_string(Layout layout) {
  return layout == Layout::pair ? "pair" : "side_by_side";
}

CameraConfig read_camera_config(const cv::FileNode& node, const std::string& where,
                                const std::filesystem::path& base_dir) {
  if (node.empty() || !node.isMap())
    throw std::runtime_error(where + ": no `camera:` section (a map)");
  CameraConfig c;
  read_string(node, "backend", c.backend, where);
  std::string layout = to_string(c.layout);
  read_string(node, "layout", layout, where);
  if (layout == "pair") {
    c.layout = Layout::pair;
  } else if (layout == "side_by_side") {
    c.layout = Layout::side_by_side;
  } else {
    fail(where, "layout '" + layout + "' unknown (expected pair or side_by_side)");
  }
  read_number(node, "width", c.width, where);
  read_number(node, "height", c.height, where);
  read_number(node, "fps", c.fps, where);
  read_number(node, "exposure_s", c.exposure_s, where);
  read_number(node, "analogue_gain", c.analogue_gain, where);
  read_number(node, "max_skew_s", c.max_skew_s, where);
  read_string(node, "left", c.left, where);
  read_string(node, "right", c.right, where);
  read_string(node, "path", c.path, where);
  if (!c.path.empty() && !base_dir.empty() && std::filesystem::path(c.path).is_relative())
    c.path = (base_dir / c.path).lexically_normal().string();
  read_bool(node, "loop", c.loop, where);
  read_bool(node, "grey", c.grey, where);
  read_number(node, "seed", c.seed, where);
  validate(c, where);
  return c;
}

void validate(const CameraConfig& c, const std::string& where) {
  if (c.backend.empty()) fail(where, "backend is empty");
  if (c.width < 0 || c.height < 0 || (c.width == 0) != (c.height == 0))
    fail(where, "width/height must both be > 0 (or both 0 for the device default), got " +
                    std::to_string(c.width) + "x" + std::to_string(c.height));
  if (!(c.fps > 0.0) || c.fps > 1000.0)
    fail(where, "fps must be in (0, 1000], got " + std::to_string(c.fps));
  if (c.exposure_s < 0.0 || c.exposure_s > 10.0)
    fail(where, "exposure_s must be in [0, 10] s (0 = auto), got " + std::to_string(c.exposure_s));
  if (c.analogue_gain < 0.0) fail(where, "analogue_gain must be >= 0 (0 = auto)");
  if (!(c.max_skew_s > 0.0))
    fail(where, "max_skew_s must be > 0, got " + std::to_string(c.max_skew_s));
  if (c.backend == "files" && c.path.empty()) fail(where, "path is required for backend files");
  if (c.backend == "v4l2" && c.left.empty())
    fail(where, "left (a V4L2 device) is required for backend v4l2");
  const bool hw = c.backend == "v4l2" || c.backend == "libcamera";
  if (hw && c.layout == Layout::pair && c.right.empty())
    fail(where, "right is required with layout pair (or set layout: side_by_side)");
  if (hw && c.layout == Layout::side_by_side && !c.right.empty())
    fail(where, "right must be empty with layout side_by_side (one device delivers both eyes)");
}

CameraConfig load_camera_config(const std::filesystem::path& file) {
  const std::string where = file.string();
  if (!std::filesystem::exists(file)) throw std::runtime_error(where + ": no such file");
  cv::FileStorage fs;
  try {
    fs.open(where, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(where + ": not a readable YAML/JSON file (" + e.msg + ")");
  }
  if (!fs.isOpened()) throw std::runtime_error(where + ": not a readable YAML/JSON file");
  return read_camera_config(fs["camera"], where, std::filesystem::absolute(file).parent_path());
}

}  // namespace sg::camera
