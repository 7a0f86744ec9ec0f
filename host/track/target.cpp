#include "track/target.hpp"

#include <opencv2/core/persistence.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <filesystem>

namespace sg::track {

namespace sf = sg::features;

namespace {

std::string rect_text(const cv::Rect& r) {
  return std::to_string(r.x) + "," + std::to_string(r.y) + "," + std::to_string(r.width) + "," +
         std::to_string(r.height);
}

}  // namespace

Target teach(const cv::Mat& image, const cv::Rect& crop, const TeachOptions& options) {
  if (image.empty()) throw TeachError("empty image");
  if (crop.width <= 0 || crop.height <= 0)
    throw TeachError("crop " + rect_text(crop) + " is empty");
  if ((crop & cv::Rect(0, 0, image.cols, image.rows)) != crop)
    throw TeachError("crop " + rect_text(crop) + " is not inside the " +
                     std::to_string(image.cols) + "x" + std::to_string(image.rows) + " image");
  const int min_side =
      options.detector == sf::Detector::surf ? sf::surf_min_image_side(options.extractor.surf) : 16;
  if (crop.width < min_side || crop.height < min_side)
    throw TeachError("crop " + rect_text(crop) + " is smaller than the " +
                     std::to_string(min_side) + " px the " + sf::to_string(options.detector) +
                     " detector needs");

  int levels = 0;
  while (std::min(crop.width, crop.height) * (1 << levels) < options.min_side_px &&
         levels < options.max_upsample_levels)
    ++levels;
  cv::Mat patch = image(crop).clone();
  if (levels > 0) cv::resize(patch, patch, cv::Size(), 1 << levels, 1 << levels, cv::INTER_LINEAR);
  sf::Features f;
  float threshold = options.extractor.surf.hessian_threshold;
  std::vector<float> thresholds = options.hessian_thresholds;
  if (options.detector != sf::Detector::surf || thresholds.empty()) thresholds = {threshold};
  for (const float th : thresholds) {
    sf::ExtractorOptions eo = options.extractor;
    eo.surf.hessian_threshold = th;
    sf::Extractor ex = sf::make_extractor(options.detector, options.descriptor, eo);
    f = ex.extract(patch);
    threshold = th;
    if (static_cast<int>(f.keypoints.size()) >= options.min_features) break;
  }
  const int n = static_cast<int>(f.keypoints.size());
  if (n < options.min_features)
    throw TeachError("crop " + rect_text(crop) + " has " + std::to_string(n) +
                     " features, needs at least " + std::to_string(options.min_features));

  Target t;
  t.detector = options.detector;
  t.descriptor = options.descriptor;
  t.image_size = image.size();
  t.crop = crop;
  // OpenCV's pixel coordinates: integers at pixel centres, so the crop's outer edges lie half
  // a pixel outside its first and last pixels, and its centre is x + (w - 1) / 2.
  const float x0 = crop.x - 0.5f, y0 = crop.y - 0.5f;
  const float x1 = crop.x + crop.width - 0.5f, y1 = crop.y + crop.height - 0.5f;
  t.corners = {cv::Point2f(x0, y0), cv::Point2f(x1, y0), cv::Point2f(x1, y1), cv::Point2f(x0, y1)};
  t.centre = cv::Point2f(0.5f * (x0 + x1), 0.5f * (y0 + y1));
  // Back to photo pixels: x = (x_up + 0.5) / 2^levels - 0.5 (centre-aligned resampling).
  const cv::Point2f origin(static_cast<float>(crop.x), static_cast<float>(crop.y));
  const float u = static_cast<float>(1 << levels);
  for (cv::KeyPoint& k : f.keypoints) {
    k.pt = cv::Point2f((k.pt.x + 0.5f) / u - 0.5f, (k.pt.y + 0.5f) / u - 0.5f) + origin;
    k.size /= u;
  }
  t.level = -levels;
  t.hessian_threshold = threshold;
  t.keypoints = std::move(f.keypoints);
  t.descriptors = f.descriptors;
  if (image.channels() == 3)
    cv::cvtColor(image(crop), t.patch, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 4)
    cv::cvtColor(image(crop), t.patch, cv::COLOR_BGRA2GRAY);
  else
    image(crop).convertTo(t.patch, CV_8U);
  return t;
}

sf::Extractor make_target_extractor(const Target& target, const sf::ExtractorOptions& options) {
  sf::ExtractorOptions o = options;
  o.surf.hessian_threshold = target.hessian_threshold;
  return sf::make_extractor(target.detector, target.descriptor, o);
}

void save_target(const Target& t, const std::string& path) {
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::WRITE);
  } catch (const cv::Exception&) {
  }
  if (!fs.isOpened()) throw std::runtime_error("cannot write target file " + path);
  fs << "detector" << sf::to_string(t.detector);
  fs << "descriptor" << sf::to_string(t.descriptor);
  fs << "image_size" << t.image_size;
  fs << "crop" << t.crop;
  fs << "corners" << std::vector<cv::Point2f>(t.corners.begin(), t.corners.end());
  fs << "centre" << t.centre;
  fs << "level" << t.level;
  fs << "hessian_threshold" << t.hessian_threshold;
  cv::write(fs, "keypoints", t.keypoints);
  fs << "descriptors" << t.descriptors;
  if (!t.patch.empty()) fs << "patch" << t.patch;
}

Target load_target(const std::string& path) {
  if (!std::filesystem::exists(path)) throw std::runtime_error("target file not found: " + path);
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception&) {
  }
  if (!fs.isOpened()) throw std::runtime_error("target file " + path + " is not readable YAML");
  auto need = [&](const char* key) {
    cv::FileNode n = fs[key];
    if (n.empty()) throw std::runtime_error("target file " + path + ": missing '" + key + "'");
    return n;
  };
  Target t;
  try {
    const std::string det = need("detector").string(), desc = need("descriptor").string();
    const auto d = sf::parse_detector(det);
    const auto e = sf::parse_descriptor(desc);
    if (!d) throw std::runtime_error("target file " + path + ": unknown detector '" + det + "'");
    if (!e) throw std::runtime_error("target file " + path + ": unknown descriptor '" + desc + "'");
    t.detector = *d;
    t.descriptor = *e;
    need("image_size") >> t.image_size;
    need("crop") >> t.crop;
    std::vector<cv::Point2f> c;
    need("corners") >> c;
    if (c.size() != 4)
      throw std::runtime_error("target file " + path + ": 'corners' needs 4 points");
    std::copy(c.begin(), c.end(), t.corners.begin());
    need("centre") >> t.centre;
    if (!fs["level"].empty()) t.level = static_cast<int>(fs["level"]);
    if (!fs["hessian_threshold"].empty())
      t.hessian_threshold = static_cast<float>(fs["hessian_threshold"]);
    if (t.level < -4 || t.level > 0)
      throw std::runtime_error("target file " + path + ": 'level' must be in -4..0");
    cv::read(need("keypoints"), t.keypoints);
    need("descriptors") >> t.descriptors;
    if (!fs["patch"].empty()) fs["patch"] >> t.patch;
  } catch (const cv::Exception& ex) {
    throw std::runtime_error("target file " + path + ": malformed (" + ex.err + ")");
  }
  if (!t.patch.empty() &&
      (t.patch.type() != CV_8UC1 || t.patch.cols != t.crop.width || t.patch.rows != t.crop.height))
    throw std::runtime_error("target file " + path + ": 'patch' must be 8-bit grey, " +
                             std::to_string(t.crop.width) + "x" + std::to_string(t.crop.height));
  if (t.keypoints.empty() || t.descriptors.rows != static_cast<int>(t.keypoints.size()))
    throw std::runtime_error("target file " + path + ": " + std::to_string(t.keypoints.size()) +
                             " keypoints but " + std::to_string(t.descriptors.rows) +
                             " descriptor rows");
  return t;
}

}  // namespace sg::track
