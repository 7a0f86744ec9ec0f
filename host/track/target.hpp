// The taught target: what the user photographed and cropped (the IATS paper, sec. 3).
//
//   Target t = sg::track::teach(photo, cv::Rect(x, y, w, h));    // features inside the crop
//   sg::track::save_target(t, "target.yaml");
//   Target u = sg::track::load_target("target.yaml");
//
// Keypoints and the crop's corners and centre are in the pixels of the taught photo (OpenCV's
// convention: integer coordinates at pixel centres, so the corners of the crop x, y, w, h are
// x - 0.5 ... x + w - 0.5 and its centre x + (w - 1) / 2); a
// detection maps them into a frame. The YAML (OpenCV FileStorage) holds the detector and
// descriptor names, the photo's size, the crop, its corners (top-left, top-right,
// bottom-right, bottom-left), the centre (the point to aim at), keypoints and descriptors.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "features/extractor.hpp"

namespace sg::track {

struct Target {
  features::Detector detector = features::Detector::surf;
  features::Descriptor descriptor = features::Descriptor::freak;
  cv::Size image_size;  // the taught photo
  cv::Rect crop;
  std::array<cv::Point2f, 4> corners;  // tl, tr, br, bl of the crop (photo pixels)
  cv::Point2f centre;                  // the point to aim at (photo pixels)
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  // one row per keypoint
};

struct TeachOptions {
  features::Detector detector = features::Detector::surf;
  features::Descriptor descriptor = features::Descriptor::freak;
  int min_features = 20;  // fewer in the crop: TeachError
  features::ExtractorOptions extractor;
};

// Bad input of teach(): an empty image, a crop outside it or empty, too few features. The
// message is one line ("crop 10,10,40,40 has 3 features, needs at least 20").
class TeachError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Features of the crop (extracted from the crop alone, so the background never enters the
// descriptors), with its corners and centre.
Target teach(const cv::Mat& image, const cv::Rect& crop, const TeachOptions& options = {});

// The extractor a target was taught with (the same options as teach's defaults).
features::Extractor make_target_extractor(const Target& target,
                                          const features::ExtractorOptions& options = {});

// YAML. load_target throws std::runtime_error naming the file and the missing or bad key.
void save_target(const Target& target, const std::string& path);
Target load_target(const std::string& path);

}  // namespace sg::track
