// One interface over every detector/descriptor pair the project offers.
//
//   auto ex = sg::features::make_extractor(Detector::surf, Descriptor::freak);   // SURF_FREAK
//   sg::features::Features f = ex.extract(image);          // keypoints + descriptors
//   auto m = sg::features::match_descriptors(f1.descriptors, f2.descriptors, ex.norm());
//
// Detectors: surf (ours, Fast-Hessian), sift, orb, brisk, akaze (OpenCV).
// Descriptors: freak (ours, 64 bytes, CV_8U), surf (ours, 64 floats, CV_32F; 128 with
// ExtractorOptions::surf.extended), and OpenCV's sift (CV_32F), orb, brisk, akaze (CV_8U).
// Binary descriptors match with cv::NORM_HAMMING, float ones with cv::NORM_L2 (see norm()).
// The akaze descriptor needs akaze keypoints; every other pair may be mixed.
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "features/freak.hpp"
#include "features/surf.hpp"

namespace sg::features {

enum class Detector { surf, sift, orb, brisk, akaze };
enum class Descriptor { freak, surf, sift, orb, brisk, akaze };

std::optional<Detector> parse_detector(std::string_view name);      // "surf", "sift", ...
std::optional<Descriptor> parse_descriptor(std::string_view name);  // "freak", "surf", ...
const char* to_string(Detector d);
const char* to_string(Descriptor d);

struct ExtractorOptions {
  int max_keypoints = 0;  // 0: no budget (ORB then keeps its default of 1000)
  SurfOptions surf;       // our detector and descriptor (threshold, octaves, extended, upright)
  FreakOptions freak;     // our binary descriptor
};

struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  // one row per keypoint (same order)
};

struct ExtractTimings {
  double detect_ms = 0;    // grey conversion + detection
  double describe_ms = 0;  // orientation + descriptors
};

// A configured detector + descriptor with reusable buffers. Movable, not copyable; not
// thread-safe (one per thread). All member functions throw std::invalid_argument on bad input
// (empty image, wrong depth, image smaller than the detector needs) with a one-line message.
class Extractor {
 public:
  Extractor(Detector detector, Descriptor descriptor, const ExtractorOptions& options);
  ~Extractor();
  Extractor(Extractor&&) noexcept;
  Extractor& operator=(Extractor&&) noexcept;

  Detector detector() const;
  Descriptor descriptor() const;
  bool binary() const;  // descriptors are bit strings (CV_8U)
  int norm() const;     // cv::NORM_HAMMING or cv::NORM_L2

  // Keypoints and descriptors of an 8-bit grey or BGR image. Descriptors may drop keypoints
  // that OpenCV's descriptors cannot describe (near the border); ours drop none.
  Features extract(const cv::Mat& image, ExtractTimings* timings = nullptr);

  // One-time set-up for images up to `image`: allocates the detector's buffers and lets OpenCV
  // initialise what it does on a first call (one extraction on a synthetic textured image of that
  // size), so that the first real extract() costs what every later one does.
  void reserve(cv::Size image);

  // The two stages alone (describe() uses the image passed to the last detect()).
  std::vector<cv::KeyPoint> detect(const cv::Mat& image);
  cv::Mat describe(std::vector<cv::KeyPoint>& keypoints);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Throws std::invalid_argument for an unsupported pair (akaze descriptor on other keypoints).
Extractor make_extractor(Detector detector, Descriptor descriptor,
                         const ExtractorOptions& options = {});

}  // namespace sg::features
