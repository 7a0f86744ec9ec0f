#include "features/extractor.hpp"

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <stdexcept>
#include <string>

#include "features/integral_image.hpp"

namespace sg::features {
namespace {

constexpr const char* kDetectorNames[] = {"surf", "sift", "orb", "brisk", "akaze"};
constexpr const char* kDescriptorNames[] = {"freak", "surf", "sift", "orb", "brisk", "akaze"};

double ms_since(int64_t t0) {
  return 1000.0 * static_cast<double>(cv::getTickCount() - t0) / cv::getTickFrequency();
}

cv::Ptr<cv::Feature2D> make_opencv(const char* name, int max_keypoints) {
  const std::string n = name;
  if (n == "sift") return cv::SIFT::create(max_keypoints);
  if (n == "orb") return cv::ORB::create(max_keypoints > 0 ? max_keypoints : 1000);
  if (n == "brisk") return cv::BRISK::create();
  if (n == "akaze") return cv::AKAZE::create();
  return {};
}

}  // namespace

std::optional<Detector> parse_detector(std::string_view name) {
  for (int i = 0; i < 5; ++i)
    if (name == kDetectorNames[i]) return static_cast<Detector>(i);
  return std::nullopt;
}
std::optional<Descriptor> parse_descriptor(std::string_view name) {
  for (int i = 0; i < 6; ++i)
    if (name == kDescriptorNames[i]) return static_cast<Descriptor>(i);
  return std::nullopt;
}
const char* to_string(Detector d) {
  return kDetectorNames[static_cast<int>(d)];
}
const char* to_string(Descriptor d) {
  return kDescriptorNames[static_cast<int>(d)];
}

struct Extractor::Impl {
  Detector detector;
  Descriptor descriptor;
  ExtractorOptions options;
  SurfDetector surf;
  cv::Ptr<cv::Feature2D> cv_detector, cv_descriptor;
  cv::Mat gray, sum;
  bool have_sum = false;

  Impl(Detector det, Descriptor desc, const ExtractorOptions& o)
      : detector(det), descriptor(desc), options(o), surf(o.surf) {
    if (desc == Descriptor::akaze && det != Detector::akaze)
      throw std::invalid_argument("the akaze descriptor needs akaze keypoints (--detector akaze)");
    if (det != Detector::surf) cv_detector = make_opencv(to_string(det), o.max_keypoints);
    if (desc != Descriptor::freak && desc != Descriptor::surf) {
      // Reuse the detector object when it is the same algorithm (shares its internal state).
      if (std::string(to_string(det)) == to_string(desc))
        cv_descriptor = cv_detector;
      else
        cv_descriptor = make_opencv(to_string(desc), 0);
    }
  }

  void to_gray(const cv::Mat& image) {
    if (image.empty()) throw std::invalid_argument("empty image");
    if (image.depth() != CV_8U) throw std::invalid_argument("expected an 8-bit image");
    if (image.channels() == 1)
      gray = image;
    else if (image.channels() == 3)
      cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    else if (image.channels() == 4)
      cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
    else
      throw std::invalid_argument("expected a grey, BGR or BGRA image");
    have_sum = false;
  }

  const cv::Mat& integral() {
    if (!have_sum) {
      if (detector == Detector::surf) {
        sum = surf.integral();
      } else {
        integral_image(gray, sum);
      }
      have_sum = true;
    }
    return sum;
  }

  std::vector<cv::KeyPoint> detect() {
    std::vector<cv::KeyPoint> kps;
    if (detector == Detector::surf) {
      surf.detect(gray, kps, options.max_keypoints);
      have_sum = false;
    } else {
      cv_detector->detect(gray, kps);
      if (options.max_keypoints > 0) cv::KeyPointsFilter::retainBest(kps, options.max_keypoints);
    }
    return kps;
  }

  cv::Mat describe(std::vector<cv::KeyPoint>& kps) {
    if (gray.empty()) throw std::invalid_argument("describe() before detect()");
    cv::Mat desc;
    switch (descriptor) {
      case Descriptor::freak:
        describe_freak(integral(), kps, options.freak, desc);
        return desc;
      case Descriptor::surf:
        if (options.surf.upright)
          for (auto& k : kps) k.angle = -1.f;
        else
          assign_surf_orientations(integral(), kps);
        describe_surf(integral(), kps, options.surf.extended, desc);
        return desc;
      default:
        break;
    }
    const bool native = std::string(to_string(detector)) == to_string(descriptor);
    if (!native) {
      // OpenCV's descriptors read kp.octave as their own pyramid level and need an angle.
      if (detector == Detector::surf) assign_surf_orientations(integral(), kps);
      for (auto& k : kps) k.octave = 0;
    }
    cv_descriptor->compute(gray, kps, desc);
    return desc;
  }
};

Extractor::Extractor(Detector detector, Descriptor descriptor, const ExtractorOptions& options)
    : impl_(std::make_unique<Impl>(detector, descriptor, options)) {}
Extractor::~Extractor() = default;
Extractor::Extractor(Extractor&&) noexcept = default;
Extractor& Extractor::operator=(Extractor&&) noexcept = default;

Detector Extractor::detector() const {
  return impl_->detector;
}
Descriptor Extractor::descriptor() const {
  return impl_->descriptor;
}
bool Extractor::binary() const {
  return impl_->descriptor != Descriptor::surf && impl_->descriptor != Descriptor::sift;
}
int Extractor::norm() const {
  return binary() ? cv::NORM_HAMMING : cv::NORM_L2;
}

std::vector<cv::KeyPoint> Extractor::detect(const cv::Mat& image) {
  impl_->to_gray(image);
  return impl_->detect();
}

cv::Mat Extractor::describe(std::vector<cv::KeyPoint>& keypoints) {
  return impl_->describe(keypoints);
}

void Extractor::reserve(cv::Size image) {
  if (image.width <= 0 || image.height <= 0) return;
  if (impl_->detector == Detector::surf) impl_->surf.reserve(image);
  // Blobs of every scale, so that every stage (detection, orientation, description) runs.
  cv::Mat texture(image, CV_8UC1);
  cv::RNG rng(1);
  rng.fill(texture, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(texture, texture, {0, 0}, 2.0);
  cv::normalize(texture, texture, 0, 255, cv::NORM_MINMAX);
  extract(texture);
}

Features Extractor::extract(const cv::Mat& image, ExtractTimings* timings) {
  Features f;
  int64_t t0 = cv::getTickCount();
  impl_->to_gray(image);
  f.keypoints = impl_->detect();
  if (timings) timings->detect_ms = ms_since(t0);
  t0 = cv::getTickCount();
  f.descriptors = impl_->describe(f.keypoints);
  if (timings) timings->describe_ms = ms_since(t0);
  return f;
}

Extractor make_extractor(Detector detector, Descriptor descriptor,
                         const ExtractorOptions& options) {
  return Extractor(detector, descriptor, options);
}

}  // namespace sg::features
