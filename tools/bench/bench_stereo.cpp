// Rectify + epipolar filter + region matching of 500 matches on a 640x480 pair, against OpenCV's
// StereoSGBM (dense, after the same rectification) on the same pair, in the same run.
// The pair is a generated scene (host/sim, default rig); the 500 matches are corners of the
// rectified left image paired with their right positions (found beforehand, off by up to 1 px,
// like feature matches).
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <memory>
#include <random>

#include "sim/default_rig.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"
#include "stereo/rectifier.hpp"
#include "stereo/stereo_matcher.hpp"

namespace {

struct Fixture {
  sg::calib::StereoCalibration rig = sg::sim::default_rig();
  sg::stereo::Rectifier rect{rig};
  cv::Mat left, right;  // raw BGR pair
  std::vector<sg::stereo::PointPair> matches;
  sg::stereo::StereoMatchOptions options;

  Fixture() {
    auto tex = std::make_shared<const sg::sim::TextureSet>();
    const sg::sim::StereoRenderer r(rig, tex);
    sg::sim::SceneOptions so;
    so.random_workpieces = 2;
    const auto pair = r.render(sg::sim::generate_scene(rig, *tex, so, 17));
    left = pair.left;
    right = pair.right;
    const double f = rect.calibration().rectified_focal(), b = rect.calibration().baseline();
    options.epipolar = sg::stereo::limits_for_depth_range(f, b, 0.3, 1.5);
    const auto rp = rect.rectify(left, right);
    cv::Mat grey;
    cv::cvtColor(rp.left, grey, cv::COLOR_BGR2GRAY);
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(grey, corners, 2000, 0.005, 5);
    sg::stereo::RegionMatchOptions ro = options.region;
    ro.min_disparity = options.epipolar.min_disparity;
    ro.max_disparity = options.epipolar.max_disparity;
    const sg::stereo::RegionMatcher m(rp.left, rp.right, ro);
    std::mt19937 g(3);
    std::uniform_real_distribution<float> u(-1, 1);
    for (const auto& c : corners) {
      const auto a = m.match(c);
      if (!a.ok()) continue;
      matches.push_back({c, {static_cast<float>(a.xr) + u(g), c.y + 0.5f * u(g)}});
      if (matches.size() == 500) break;
    }
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_RectifyEpipolarRegion500(benchmark::State& state) {
  const Fixture& f = fixture();
  int kept = 0;
  for (auto _ : state) {
    const auto rp = f.rect.rectify(f.left, f.right);
    const auto res = sg::stereo::match_stereo(rp.left, rp.right, f.matches, f.options);
    kept = res.counts.left_right;
    benchmark::DoNotOptimize(res.kept.data());
  }
  state.counters["matches"] = static_cast<double>(f.matches.size());
  state.counters["kept"] = kept;
}
BENCHMARK(BM_RectifyEpipolarRegion500)->Unit(benchmark::kMillisecond);

void BM_RectifyStereoSGBM(benchmark::State& state) {
  const Fixture& f = fixture();
  const int ndisp = ((static_cast<int>(f.options.epipolar.max_disparity) + 15) / 16) * 16;
  auto sgbm = cv::StereoSGBM::create(0, ndisp, 5, 8 * 3 * 25, 32 * 3 * 25, 1, 0, 10, 100, 2,
                                     cv::StereoSGBM::MODE_SGBM);
  for (auto _ : state) {
    const auto rp = f.rect.rectify(f.left, f.right);
    cv::Mat disp;
    sgbm->compute(rp.left, rp.right, disp);
    benchmark::DoNotOptimize(disp.data);
  }
  state.counters["num_disparities"] = ndisp;
}
BENCHMARK(BM_RectifyStereoSGBM)->Unit(benchmark::kMillisecond);

void BM_RectifyOnly(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state) {
    const auto rp = f.rect.rectify(f.left, f.right);
    benchmark::DoNotOptimize(rp.left.data);
  }
}
BENCHMARK(BM_RectifyOnly)->Unit(benchmark::kMillisecond);

// Not a peer comparison: what one generated 640x480 pair costs the scene generator.
void BM_SimRenderPair(benchmark::State& state) {
  const Fixture& f = fixture();
  auto tex = std::make_shared<const sg::sim::TextureSet>();
  const sg::sim::StereoRenderer r(f.rig, tex);
  sg::sim::SceneOptions so;
  so.random_workpieces = 2;
  const auto scene = sg::sim::generate_scene(f.rig, *tex, so, 17);
  uint64_t frame = 0;
  for (auto _ : state) {
    const auto p = r.render(scene, frame++);
    benchmark::DoNotOptimize(p.left.data);
  }
}
BENCHMARK(BM_SimRenderPair)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
