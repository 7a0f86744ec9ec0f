// sg-track-pi-workload: the tracker's work per frame, for instruction counting with callgrind
// (the Pi 4 estimate of BENCHMARKS.md, section Tracking). The sequence is bench_track's (the
// generated 640x480 one of tests/track: a 160 px target moving, turning and scaling); the
// target is taught from frame 0, frame 0 is searched whole (sg_track_redetect), then frames
// 1..N are tracked in their predicted regions (sg_track_frames). callgrind's --toggle-collect
// selects one of the two:
//   valgrind --tool=callgrind --collect-atstart=no --toggle-collect=sg_track_frames
//     build/host/bin/sg-track-pi-workload surf:freak 60
// Prints the frames tracked and found. Single-threaded under OPENCV_FOR_THREADS_NUM=1.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "generated_sequence.hpp"
#include "track/tracker.hpp"

namespace sf = sg::features;

extern "C" __attribute__((noinline)) int sg_track_redetect(sg::track::Tracker& tr,
                                                           const cv::Mat& frame, double t) {
  return tr.step(frame, t).found ? 1 : 0;
}

extern "C" __attribute__((noinline)) int sg_track_frames(sg::track::Tracker& tr,
                                                         const sg::test::GeneratedSequence& s,
                                                         int n) {
  int found = 0;
  for (int i = 1; i <= n; ++i)
    found += tr.step(s.frames[size_t(i)].image, s.frames[size_t(i)].t).found;
  return found;
}

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: sg-track-pi-workload surf:freak|orb:orb|sift:sift [FRAMES]\n");
    return 2;
  }
  try {
    const std::string pair = argv[1];
    const auto colon = pair.find(':');
    const auto det = sf::parse_detector(pair.substr(0, colon));
    const auto desc =
        colon == std::string::npos ? std::nullopt : sf::parse_descriptor(pair.substr(colon + 1));
    const int n = argc == 3 ? std::atoi(argv[2]) : 60;
    if (!det || !desc || n < 1 || n > 119) {
      std::fprintf(stderr, "sg-track-pi-workload: unknown pipeline '%s' or FRAMES not 1..119\n",
                   argv[1]);
      return 2;
    }
    const sg::test::GeneratedSequence s = sg::test::generate_sequence(120);
    sg::track::TeachOptions to;
    to.detector = *det;
    to.descriptor = *desc;
    sg::track::Tracker tr(sg::track::teach(s.frames[0].image, s.crop, to));
    const int first = sg_track_redetect(tr, s.frames[0].image, s.frames[0].t);
    const int found = sg_track_frames(tr, s, n);
    std::printf("%s: frame 0 found %d; frames 1..%d found %d\n", argv[1], first, n, found);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sg-track-pi-workload: %s\n", e.what());
    return 1;
  }
}
