// Camera configuration: the `camera:` section of a cell YAML file (OpenCV FileStorage).
//
//   camera:
//     backend: libcamera     files | v4l2 | libcamera | sim (or any backend a caller adds)
//     layout: pair           pair: two sensors; side_by_side: one frame, left half | right half
//     width: 640             per eye, pixels (0 and 0: the device's default)
//     height: 480
//     fps: 30
//     exposure_s: 0          0 = automatic exposure
//     analogue_gain: 0       0 = automatic gain
//     max_skew_s: 0.004      left/right sensor timestamps further apart are warned about (frames
//                            more than max(max_skew_s, half a frame period) apart never pair)
//     left: "0"              libcamera id or index / V4L2 device / (files) name prefix
//     right: "1"
//     path: pairs/           files: a folder of pairs or a side-by-side video
//     loop: false            files: start over at the end
//     grey: false            deliver 8-bit grey instead of BGR
//
// In the YAML itself, put comments on lines of their own: FileStorage reads "pair  # x" as the
// string "pair  # x".
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>
#include <string>

namespace sg::camera {

enum class Layout { pair, side_by_side };

struct CameraConfig {
  std::string backend = "files";
  Layout layout = Layout::pair;
  int width = 640;  // per eye; 0 keeps the device's default
  int height = 480;
  double fps = 30.0;
  double exposure_s = 0.0;     // 0 = auto
  double analogue_gain = 0.0;  // 0 = auto
  double max_skew_s = 0.004;
  std::string left;   // libcamera camera id / V4L2 device / files name prefix
  std::string right;  // empty with layout side_by_side
  std::string path;   // files backend: folder or video
  bool loop = false;
  bool grey = false;
  int seed = 0;  // for generated sources (sim)
};

// Reads a `camera:` node; `where` names the file for error messages. A relative `path` is
// resolved against `base_dir` (the folder of the file it came from; empty: left as written).
// Throws std::runtime_error with one line ("cell.yaml: camera.fps must be > 0, got -1") on a
// malformed value.
CameraConfig read_camera_config(const cv::FileNode& node, const std::string& where,
                                const std::filesystem::path& base_dir = {});

// Opens a YAML/JSON file and reads its top-level `camera` section (a relative `path` is
// resolved against the file's folder, like every path of a cell configuration).
CameraConfig load_camera_config(const std::filesystem::path& file);

// Throws like read_camera_config when the values do not make sense together.
void validate(const CameraConfig& config, const std::string& where);

const char* to_string(Layout layout);

}  // namespace sg::camera
