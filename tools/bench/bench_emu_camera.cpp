// bench_emu_camera: one frame of station-emu's overview camera (OverviewCamera::render), the
// part of the tracking demo's loop that is the emulator's and not the tracker's: 640 x 480 at
// the TS16's field of view, the telescope on the target at the rail's start, the scene at a
// new time per frame. default: the emulator's default scene (50 cm target, ~115 px); small: a
// 25 cm one (tools/demo-station --target small). Wall time per frame (the render uses
// cv::parallel_for_); OPENCV_FOR_THREADS_NUM=1 for one core. render_linear: the ray casting
// alone; host_sim_stereo: the same frame through host/sim's stereo renderer, which station-emu
// used before EmuRenderer.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "emu_config.hpp"
#include "emu_scene.hpp"
#include "overview_camera.hpp"
#include "sim/renderer.hpp"

namespace {

namespace sim = sg::sim;

void render(benchmark::State& state, bool small_target) {
  sg::station_emu::EmuConfig cfg;
  if (small_target) {
    cfg.target_size = {0.25, 0.25, 0.02};
    cfg.target_texel_m = 0.00066;
  }
  cfg.script.keys = {{0.0, 0.0}, {100.0, 4.0}};  // 4 cm/s along the rail
  const sg::station_emu::EmuScene scene(cfg);
  const sg::station_emu::OverviewCamera cam(scene);
  const double hz = std::atan2(-2.0, 10.0) + 2 * std::numbers::pi;
  const double v = std::acos(-1.45 / std::sqrt(100 + 4 + 1.45 * 1.45));
  uint64_t i = 0;
  for (auto _ : state) {
    const double t = 0.033 * static_cast<double>(i);
    const cv::Mat img = cam.render(t, hz + 0.004 * t, v, i);
    benchmark::DoNotOptimize(img.data);
    ++i;
  }
  state.counters["rate_hz"] =
      benchmark::Counter(static_cast<double>(i), benchmark::Counter::kIsRate);
}

// The ray casting alone (no blur, noise, 8-bit conversion).
void render_linear(benchmark::State& state) {
  sg::station_emu::EmuConfig cfg;
  const sg::station_emu::EmuScene scene(cfg);
  const sg::station_emu::EmuRenderer r(sg::station_emu::overview_camera_matrix(cfg.camera),
                                       cv::Size(cfg.camera.width, cfg.camera.height));
  const double hz = std::atan2(-2.0, 10.0) + 2 * std::numbers::pi;
  const double v = std::acos(-1.45 / std::sqrt(100 + 4 + 1.45 * 1.45));
  const sim::SimScene s = scene.seen_from_camera(0.0, hz, v);
  for (auto _ : state) {
    const cv::Mat img = r.render_linear(s);
    benchmark::DoNotOptimize(img.data);
  }
}

// The same scene through host/sim's stereo renderer, as station-emu rendered it before
// EmuRenderer (a pair, of which the camera used the left view).
void host_sim_stereo(benchmark::State& state) {
  sg::station_emu::EmuConfig cfg;
  const sg::station_emu::EmuScene scene(cfg);
  const cv::Matx33d K = sg::station_emu::overview_camera_matrix(cfg.camera);
  const cv::Size size(cfg.camera.width, cfg.camera.height);
  const cv::Mat D = cv::Mat::zeros(1, 5, CV_64F);
  const cv::Mat T = (cv::Mat_<double>(3, 1) << -0.01, 0, 0);
  const sim::StereoRenderer r(sg::calib::make_stereo_calibration(size, cv::Mat(K), D, cv::Mat(K), D,
                                                                 cv::Mat::eye(3, 3, CV_64F), T),
                              std::make_shared<sim::TextureSet>());
  const double hz = std::atan2(-2.0, 10.0) + 2 * std::numbers::pi;
  const double v = std::acos(-1.45 / std::sqrt(100 + 4 + 1.45 * 1.45));
  uint64_t i = 0;
  for (auto _ : state) {
    const auto pair = r.render(scene.seen_from_camera(0.033 * double(i), hz, v), i, 1);
    benchmark::DoNotOptimize(pair.left.data);
    ++i;
  }
}

}  // namespace

BENCHMARK(host_sim_stereo)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(render_linear)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(render, default_scene, false)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(render, small_target, true)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
