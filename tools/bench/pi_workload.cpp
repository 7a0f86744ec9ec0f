// sg-pi-workload: the feature stage of a stereo locate on one pair (detect + describe both
// images, match left to right), for instruction counting with callgrind (tools/pi-instructions):
// the work is inside sg_pi_feature_stage(), which callgrind's --toggle-collect selects.
//   sg-pi-workload LEFT RIGHT surf:freak|orb:orb|sift:sift
// Linked with --as-needed so that no video library (whose start-up code valgrind cannot run)
// is loaded.
#include "features/extractor.hpp"
#include "features/matching.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <exception>
#include <string>

extern "C" __attribute__((noinline)) std::size_t sg_pi_feature_stage(sg::features::Extractor& ex,
                                                                     const cv::Mat& l,
                                                                     const cv::Mat& r) {
  const sg::features::Features fl = ex.extract(l);
  const sg::features::Features fr = ex.extract(r);
  return sg::features::match_descriptors(fl.descriptors, fr.descriptors, ex.norm()).size();
}

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: sg-pi-workload LEFT RIGHT surf:freak|orb:orb|sift:sift\n");
    return 2;
  }
  try {
    const std::string pair = argv[3];
    const auto colon = pair.find(':');
    const auto det = sg::features::parse_detector(pair.substr(0, colon));
    const auto desc = colon == std::string::npos
                          ? std::nullopt
                          : sg::features::parse_descriptor(pair.substr(colon + 1));
    if (!det || !desc) {
      std::fprintf(stderr, "sg-pi-workload: unknown pipeline '%s'\n", argv[3]);
      return 2;
    }
    const cv::Mat l = cv::imread(argv[1], cv::IMREAD_GRAYSCALE);
    const cv::Mat r = cv::imread(argv[2], cv::IMREAD_GRAYSCALE);
    if (l.empty() || r.empty()) {
      std::fprintf(stderr, "sg-pi-workload: cannot read %s or %s\n", argv[1], argv[2]);
      return 1;
    }
    auto ex = sg::features::make_extractor(*det, *desc);
    const std::size_t matches = sg_pi_feature_stage(ex, l, r);
    std::printf("%s %dx%d matches %zu\n", argv[3], l.cols, l.rows, matches);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sg-pi-workload: %s\n", e.what());
    return 1;
  }
}
