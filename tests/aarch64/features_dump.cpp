// sg-features-dump IMAGE OUT.yml: SURF keypoints with FREAK and SURF descriptors of one image,
// written with cv::FileStorage. The native build's output is the reference the aarch64 build's
// feature code is compared against (tests/aarch64/neon_features_test.cpp).
#include "features/extractor.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: sg-features-dump IMAGE OUT.yml\n");
    return 2;
  }
  try {
    const cv::Mat image = cv::imread(argv[1], cv::IMREAD_GRAYSCALE);
    if (image.empty()) {
      std::fprintf(stderr, "sg-features-dump: cannot read image %s\n", argv[1]);
      return 1;
    }
    using sg::features::Descriptor;
    using sg::features::Detector;
    auto freak = sg::features::make_extractor(Detector::surf, Descriptor::freak);
    auto surf = sg::features::make_extractor(Detector::surf, Descriptor::surf);
    const sg::features::Features f = freak.extract(image);
    const sg::features::Features s = surf.extract(image);
    cv::FileStorage out(argv[2], cv::FileStorage::WRITE);
    if (!out.isOpened()) {
      std::fprintf(stderr, "sg-features-dump: cannot write %s\n", argv[2]);
      return 1;
    }
    cv::write(out, "keypoints", f.keypoints);
    out << "freak" << f.descriptors;
    cv::write(out, "surf_keypoints", s.keypoints);
    out << "surf" << s.descriptors;
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sg-features-dump: %s\n", e.what());
    return 1;
  }
}
