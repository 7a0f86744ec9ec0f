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
// bottom-right, bottom-left), the centre (the point to aim at), keypoints and descriptors, and
// the crop's grey pixels (`patch`).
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
  // The pyramid level the features were taken at: 0 the photo's resolution, -1 twice it,
  // -2 four times (a small crop is enlarged until its smaller side has min_side_px). A frame
  // is searched at the level where the target has about this resolution.
  int level = 0;
  // SURF's det(H) threshold the features were taken with (detection uses the same).
  float hessian_threshold = 40.f;
  // The crop's own pixels (8-bit grey, at the photo's resolution): the template that refines a
  // detection by intensity (DetectOptions::refine). Empty in target files written before it.
  cv::Mat patch;
};

struct TeachOptions {
  features::Detector detector = features::Detector::surf;
  features::Descriptor descriptor = features::Descriptor::freak;
  int min_features = 20;  // fewer in the crop: TeachError
  int min_side_px = 128;  // enlarge a smaller crop (by 2 or 4) before extracting
  int max_upsample_levels = 2;
  // SURF thresholds tried in turn until the crop has min_features (a small or soft target
  // needs a lower one than the detector's default).
  std::vector<float> hessian_thresholds{40.f, 20.f, 10.f, 5.f};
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

// The extractor a target was taught with (`options` with the target's SURF threshold).
features::Extractor make_target_extractor(const Target& target,
                                          const features::ExtractorOptions& options = {});

// YAML. load_target throws std::runtime_error naming the file and the missing or bad key.
void save_target(const Target& target, const std::string& path);
Target load_target(const std::string& path);

}  // namespace sg::track
