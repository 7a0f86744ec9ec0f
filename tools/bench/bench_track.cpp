// bench_track: Tracker::step per frame on the generated 640x480 sequence of the tracker's tests
// (a 160 px textured target moving, turning and scaling over a textured background, 30 fps),
// per method: surf_freak (ours), orb_orb and sift_sift (OpenCV) in the same tracker. Each
// iteration is one frame; the sequence repeats. Counters: rate_hz (frames per second of one
// core), found (fraction of frames), redetect (fraction searched whole).
#include <benchmark/benchmark.h>

#include <vector>

#include "generated_sequence.hpp"
#include "track/tracker.hpp"

namespace {

namespace sf = sg::features;

const sg::test::GeneratedSequence& sequence() {
  static const sg::test::GeneratedSequence s = sg::test::generate_sequence(120);
  return s;
}

void track(benchmark::State& state, sf::Detector det, sf::Descriptor des) {
  const auto& seq = sequence();
  sg::track::TeachOptions to;
  to.detector = det;
  to.descriptor = des;
  sg::track::Tracker tr(sg::track::teach(seq.frames[0].image, seq.crop, to));
  size_t i = 0;
  double t = 0;
  int64_t frames = 0, found = 0, redetect = 0;
  for (auto _ : state) {
    const auto& f = seq.frames[i];
    const sg::track::TrackResult r = tr.step(f.image, t);
    benchmark::DoNotOptimize(r.centre);
    found += r.found;
    redetect += r.redetected;
    ++frames;
    t += 1.0 / 30;
    if (++i == seq.frames.size()) i = 0;  // a jump back: the tracker re-detects
  }
  state.counters["rate_hz"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["found"] = static_cast<double>(found) / std::max<int64_t>(1, frames);
  state.counters["redetect"] = static_cast<double>(redetect) / std::max<int64_t>(1, frames);
}

}  // namespace

BENCHMARK_CAPTURE(track, surf_freak, sf::Detector::surf, sf::Descriptor::freak)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(3);
BENCHMARK_CAPTURE(track, orb_orb, sf::Detector::orb, sf::Descriptor::orb)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(3);
BENCHMARK_CAPTURE(track, sift_sift, sf::Detector::sift, sf::Descriptor::sift)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(3);

BENCHMARK_MAIN();
