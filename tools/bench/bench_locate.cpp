// bench_locate: Locator::locate on one generated stereo pair (640x480, workpiece at ~0.5 m),
// per method (surf_freak, orb_orb, sift_sift), thread count (1, 2) and mode (0: the whole image,
// 1: tracking by region, features only around the instance a first full locate found; 2:
// Locator::track from that instance, as the daemon does: the face aligned from its pose first).
// Counters: mean ms per stage (rectify, features, match, homography, stereo, centre, pose, align)
// and found (0/1).
//
// BM_Real_*: issue 15's realistic case (realistic_scene.hpp): a model taught by build_model from a
// 360 x 240 px photo-like face (thousands of keypoints), a scene on a finely textured table; one
// thread; arguments (mode as above, or 3: mode 2 on the next pair, the part moved 30 mm; matcher;
// scene keypoint budget): matcher 0 brute force, 1 LSH, 2-4 the multi-index hash
// (LocateOptions::multi_index_*) with probe radius 0-2. Extra counters: model_kp (model rows),
// scene_kp (keypoints of the searched, resampled left image), matches (ratio-test matches) and
// from_last_pose.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include <map>
#include <memory>
#include <optional>

#include "locate/locator.hpp"
#include "realistic_scene.hpp"
#include "sim/default_rig.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"
#include "sim/workpiece_reference.hpp"

namespace {

// Stage times of one locate() added to a running sum.
void add_timings(sg::locate::StageTimings& sum, const sg::locate::StageTimings& t) {
  sum.rectify += t.rectify;
  sum.features += t.features;
  sum.match += t.match;
  sum.homography += t.homography;
  sum.stereo += t.stereo;
  sum.centre += t.centre;
  sum.pose += t.pose;
  sum.align += t.align;
}

struct Scene {
  sg::calib::StereoCalibration rig = sg::sim::default_rig();
  std::shared_ptr<const sg::sim::TextureSet> tex = std::make_shared<const sg::sim::TextureSet>();
  sg::sim::WorkpieceSpec part;
  sg::sim::RenderedPair pair;
  Scene() {
    sg::sim::SceneOptions so;
    so.min_distance = 0.45;
    so.max_distance = 0.55;
    pair = sg::sim::StereoRenderer(rig, tex).render(sg::sim::generate_scene(rig, *tex, so, 7001), 0,
                                                    2);
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

void locate(benchmark::State& state, sg::features::Detector det, sg::features::Descriptor des,
            bool lsh = false, bool multi_index = false) {
  const Scene& s = scene();
  const int threads = static_cast<int>(state.range(0));
  cv::setNumThreads(threads);
  sg::locate::ModelSpec spec = sg::sim::sim_model_spec(s.part);
  spec.detector = det;
  spec.descriptor = des;
  sg::locate::LocateOptions opt;
  opt.threads = threads;
  opt.lsh_index = lsh;
  opt.multi_index_min_rows = multi_index ? 1 : 0;
  sg::locate::Locator loc(sg::sim::build_sim_model(s.tex, s.part, spec), s.rig,
                          cv::Affine3d::Identity(), opt);
  cv::Rect region;
  std::optional<sg::locate::Instance> last;
  if (state.range(1) >= 1) {
    const auto first = loc.locate(s.pair.left, s.pair.right);
    if (first.found && state.range(1) == 1)
      region = sg::locate::tracking_region(first.instances.front(), s.pair.left.size());
    if (first.found && state.range(1) == 2) last = first.instances.front();
  }
  sg::locate::StageTimings sum;
  int found = 0;
  for (auto _ : state) {
    const auto r = last ? loc.track(s.pair.left, s.pair.right, *last)
                        : loc.locate(s.pair.left, s.pair.right, region);
    benchmark::DoNotOptimize(r.found);
    add_timings(sum, r.timings_ms);
    found = r.found ? 1 : 0;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["rectify_ms"] = sum.rectify / n;
  state.counters["features_ms"] = sum.features / n;
  state.counters["match_ms"] = sum.match / n;
  state.counters["homography_ms"] = sum.homography / n;
  state.counters["stereo_ms"] = sum.stereo / n;
  state.counters["centre_ms"] = sum.centre / n;
  state.counters["pose_ms"] = sum.pose / n;
  state.counters["align_ms"] = sum.align / n;
  state.counters["found"] = found;
}

void BM_Locate_SurfFreak(benchmark::State& s) {
  locate(s, sg::features::Detector::surf, sg::features::Descriptor::freak);
}
// The same with the model's neighbours from an LSH index (LocateOptions::lsh_index).
void BM_Locate_SurfFreakLsh(benchmark::State& s) {
  locate(s, sg::features::Detector::surf, sg::features::Descriptor::freak, true);
}
// ... and from the multi-index hash (LocateOptions::multi_index_min_rows 1).
void BM_Locate_SurfFreakMih(benchmark::State& s) {
  locate(s, sg::features::Detector::surf, sg::features::Descriptor::freak, false, true);
}
void BM_Locate_OrbLsh(benchmark::State& s) {
  locate(s, sg::features::Detector::orb, sg::features::Descriptor::orb, true);
}
void BM_Locate_Orb(benchmark::State& s) {
  locate(s, sg::features::Detector::orb, sg::features::Descriptor::orb);
}
void BM_Locate_Sift(benchmark::State& s) {
  locate(s, sg::features::Detector::sift, sg::features::Descriptor::sift);
}

// Threads 1 and 2, each over the whole image and tracking.
void modes(benchmark::internal::Benchmark* b) {
  for (int track : {0, 1, 2})
    for (int threads : {1, 2}) b->Args({threads, track});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

const sg::bench::RealisticCase& real_case() {
  static const sg::bench::RealisticCase c;
  return c;
}

void real(benchmark::State& state, sg::features::Detector det, sg::features::Descriptor des) {
  const sg::bench::RealisticCase& c = real_case();
  cv::setNumThreads(1);
  sg::locate::LocateOptions opt;
  opt.threads = 1;
  opt.lsh_index = state.range(1) == 1;
  opt.multi_index_min_rows = 0;
  if (state.range(1) >= 2) {
    opt.multi_index_min_rows = 1;
    opt.multi_index_radius = static_cast<int>(state.range(1) - 2);
  }
  opt.extractor.max_keypoints = static_cast<int>(state.range(2));
  sg::locate::WorkpieceModel model = c.model(det, des);
  const int model_kp = model.size();
  sg::locate::Locator loc(std::move(model), c.rig, cv::Affine3d::Identity(), opt);
  cv::Rect region;
  std::optional<sg::locate::Instance> last;
  const auto first = loc.locate(c.pair.left, c.pair.right);
  if (state.range(0) == 1 && first.found)
    region = sg::locate::tracking_region(first.instances.front(), c.pair.left.size());
  if (state.range(0) >= 2 && first.found) last = first.instances.front();
  // Mode 3: the next pair, the part moved 30 mm (realistic_scene.hpp), tracked from the first.
  const sg::sim::RenderedPair& p = state.range(0) == 3 ? c.moved : c.pair;
  sg::locate::StageTimings sum;
  int found = 0, scene_kp = 0, matches = 0, from_last_pose = 0;
  for (auto _ : state) {
    const auto r = last ? loc.track(p.left, p.right, *last) : loc.locate(p.left, p.right, region);
    benchmark::DoNotOptimize(r.found);
    add_timings(sum, r.timings_ms);
    found = r.found ? 1 : 0;
    from_last_pose = r.found && r.instances[0].found_by == "last_pose" ? 1 : 0;
    scene_kp = r.features;
    matches = r.matches;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["features_ms"] = sum.features / n;
  state.counters["match_ms"] = sum.match / n;
  state.counters["homography_ms"] = sum.homography / n;
  state.counters["stereo_ms"] = sum.stereo / n;
  state.counters["align_ms"] = sum.align / n;
  state.counters["rest_ms"] = (sum.rectify + sum.centre + sum.pose) / n;
  state.counters["found"] = found;
  state.counters["model_kp"] = model_kp;
  state.counters["scene_kp"] = scene_kp;
  state.counters["matches"] = matches;
  state.counters["from_last_pose"] = from_last_pose;
}

void BM_Real_SurfFreak(benchmark::State& s) {
  real(s, sg::features::Detector::surf, sg::features::Descriptor::freak);
}
void BM_Real_Orb(benchmark::State& s) {
  real(s, sg::features::Detector::orb, sg::features::Descriptor::orb);
}
void BM_Real_Sift(benchmark::State& s) {
  real(s, sg::features::Detector::sift, sg::features::Descriptor::sift);
}

// Whole image and tracking, each matcher (binary descriptors only), no budget and 2000.
void real_binary(benchmark::internal::Benchmark* b) {
  for (int track : {0, 1}) {
    for (int matcher : {0, 1, 2, 3, 4}) b->Args({track, matcher, 0});
    for (int matcher : {0, 3}) b->Args({track, matcher, 2000});
  }
  b->Args({2, 3, 0});  // Locator::track, the default matcher for its fallback
  b->Args({3, 3, 0});  // the same on the pair with the part moved 30 mm
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}
void real_float(benchmark::internal::Benchmark* b) {
  for (int track : {0, 1, 2, 3}) b->Args({track, 0, 0});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

// The first locate after construction (what a daemon's first pair pays), the Locator built
// outside the timing; compare with BM_Real_SurfFreak/0/0/0 (the steady state).
void BM_Real_FirstLocate(benchmark::State& state) {
  const sg::bench::RealisticCase& c = real_case();
  cv::setNumThreads(1);
  const sg::locate::WorkpieceModel model =
      c.model(sg::features::Detector::surf, sg::features::Descriptor::freak);
  sg::locate::StageTimings sum;
  double construct_ms = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const auto t0 = cv::getTickCount();
    sg::locate::Locator loc(model, c.rig);
    construct_ms += 1e3 * static_cast<double>(cv::getTickCount() - t0) / cv::getTickFrequency();
    state.ResumeTiming();
    const auto r = loc.locate(c.pair.left, c.pair.right);
    benchmark::DoNotOptimize(r.found);
    sum.features += r.timings_ms.features;
    sum.match += r.timings_ms.match;
    sum.rectify += r.timings_ms.rectify;
    sum.align += r.timings_ms.align;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["construct_ms"] = construct_ms / n;
  state.counters["rectify_ms"] = sum.rectify / n;
  state.counters["features_ms"] = sum.features / n;
  state.counters["match_ms"] = sum.match / n;
  state.counters["align_ms"] = sum.align / n;
}

BENCHMARK(BM_Real_FirstLocate)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_Real_SurfFreak)->Apply(real_binary);
BENCHMARK(BM_Real_Orb)->Apply(real_binary);
BENCHMARK(BM_Real_Sift)->Apply(real_float);

BENCHMARK(BM_Locate_SurfFreak)->Apply(modes);
BENCHMARK(BM_Locate_SurfFreakLsh)->Apply(modes);
BENCHMARK(BM_Locate_SurfFreakMih)->Apply(modes);
BENCHMARK(BM_Locate_Orb)->Apply(modes);
BENCHMARK(BM_Locate_OrbLsh)->Apply(modes);
BENCHMARK(BM_Locate_Sift)->Apply(modes);

}  // namespace

BENCHMARK_MAIN();
