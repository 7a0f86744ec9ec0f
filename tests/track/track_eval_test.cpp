// track-eval on generated tracks with known truth: a reference of a gently curved rail path
// (10 um noise, the laser tracker), our track on the same path with 0.3 mm noise and an
// injected bias; the bias is found within 0.5 mm and the deviations after it match the noise;
// with --no-bias the deviation shows the bias; a track that does not overlap in time is refused.
#include <gtest/gtest.h>

#include <unistd.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <fstream>

#include "station_emu_fixture.hpp"
#include "track/track_eval.hpp"

namespace st = sg::track;

namespace {

// The rail: 4 m along y at x = 10 with a 2 cm bow in x and 1 cm in z.
Eigen::Vector3d path(double y) {
  const double s = y / 2.0;
  return {10.0 + 0.02 * (1 - s * s), y, -1.45 + 0.01 * s * s * s};
}

std::vector<st::TimedPoint> sample(double t0, double t1, double hz, double noise,
                                   const Eigen::Vector3d& bias, unsigned seed) {
  cv::RNG rng(seed);
  std::vector<st::TimedPoint> out;
  for (double t = t0; t <= t1; t += 1 / hz) {
    const double y = -2 + 4 * (t - t0) / (t1 - t0);
    Eigen::Vector3d p = path(y) + bias;
    p += Eigen::Vector3d(rng.gaussian(noise), rng.gaussian(noise), rng.gaussian(noise));
    out.push_back({t, p});
  }
  return out;
}

}  // namespace

TEST(TrackEval, FindsTheInjectedBiasAndTheNoiseBehindIt) {
  const Eigen::Vector3d bias(0.005, 0.0, -0.002);  // the paper's 5 mm in X, and 2 mm in Z
  const auto ref = sample(0, 10, 100, 10e-6, Eigen::Vector3d::Zero(), 1);
  const auto ours = sample(0.05, 9.95, 5, 0.3e-3, bias, 2);
  const st::TrackEvaluation ev = st::evaluate_track(ours, ref);
  EXPECT_EQ(ev.points, static_cast<int>(ours.size()));
  EXPECT_NEAR(std::abs(ev.direction.y()), 1.0, 1e-3);
  // Across the rail (x, z) within 0.5 mm; along it (y) the bow makes it observable, weakly.
  EXPECT_NEAR(ev.bias_m.x(), bias.x(), 0.5e-3);
  EXPECT_NEAR(ev.bias_m.z(), bias.z(), 0.5e-3);
  EXPECT_GT(ev.bias_sigma_m.x(), 0);
  EXPECT_LT(std::abs(ev.bias_m.x() - bias.x()), 4 * ev.bias_sigma_m.x() + 1e-5);
  // 2-D lateral noise of 0.3 mm per axis: mean |l| = 0.3 sqrt(pi / 2) = 0.38 mm.
  EXPECT_NEAR(ev.lateral_rms_m, 0.3e-3 * std::sqrt(2.0), 0.12e-3);
  EXPECT_LT(ev.lateral_mean_m, 0.6e-3);
  EXPECT_GT(ev.lateral_max_m, ev.lateral_rms_m);

  st::EvalOptions keep;
  keep.remove_bias = false;
  const st::TrackEvaluation raw = st::evaluate_track(ours, ref, keep);
  EXPECT_GT(raw.lateral_mean_m, 4.5e-3);
  EXPECT_NEAR(raw.bias_m.x(), ev.bias_m.x(), 1e-9);
}

TEST(TrackEval, StraightTrackHasNoAlongBiasAndNoOverlapIsRefused) {
  std::vector<st::TimedPoint> ref, ours;
  for (int i = 0; i <= 100; ++i) ref.push_back({i * 0.1, {10.0, -2 + 0.04 * i, -1.45}});
  for (int i = 0; i <= 20; ++i) ours.push_back({i * 0.5, {10.003, -2 + 0.2 * i, -1.45}});
  const st::TrackEvaluation ev = st::evaluate_track(ours, ref);
  EXPECT_FALSE(ev.bias_along_observable);
  EXPECT_NEAR(ev.bias_m.x(), 0.003, 1e-9);
  EXPECT_NEAR(ev.bias_m.y(), 0.0, 1e-9);
  EXPECT_LT(ev.lateral_max_m, 1e-9);

  std::vector<st::TimedPoint> later = ours;
  for (auto& p : later) p.t += 100;
  try {
    st::evaluate_track(later, ref);
    FAIL() << "no overlap accepted";
  } catch (const st::EvalError& e) {
    EXPECT_NE(std::string(e.what()).find("do not overlap in time"), std::string::npos) << e.what();
  }
}

TEST(CliTrackEval, JsonKeysPlotAndBadInput) {
  const std::string dir = "/tmp/sg-track-eval-" + std::to_string(::getpid());
  const std::string ref = dir + "-ref.csv", ours = dir + "-ours.csv", plot = dir + ".png";
  {
    std::ofstream r(ref), o(ours);
    r << "t,x,y,z\n";
    for (const auto& p : sample(0, 10, 50, 10e-6, Eigen::Vector3d::Zero(), 3))
      r << p.t << "," << p.p.x() << "," << p.p.y() << "," << p.p.z() << "\n";
    o << "t,hz,v,s,x,y,z,found\n";
    for (const auto& p : sample(0.1, 9.9, 5, 0.2e-3, Eigen::Vector3d(0.005, 0, 0), 4)) {
      char line[200];
      std::snprintf(line, sizeof line, "%.6f,1.0,1.7,10.2,%.6f,%.6f,%.6f,1\n", p.t, p.p.x(),
                    p.p.y(), p.p.z());
      o << line;
    }
    o << "5.0,1.0,1.7,,,,,0\n";  // a lost frame: no point
  }
  std::string out, err;
  ASSERT_EQ(sg::test::run_stereograsp("track-eval --track " + ours + " --reference " + ref +
                                          " --degree 4 --plot " + plot + " --json",
                                      &out, &err),
            0)
      << err;
  const auto j = nlohmann::json::parse(out);
  for (const char* k :
       {"points", "lateral_mean_m", "lateral_rms_m", "lateral_max_m", "bias_m", "bias_sigma_m"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["points"].get<int>(), 50);
  EXPECT_NEAR(j["bias_m"][0].get<double>(), 0.005, 0.5e-3);
  EXPECT_LT(j["lateral_mean_m"].get<double>(), 0.6e-3);
  EXPECT_TRUE(std::ifstream(plot).good());
  ASSERT_EQ(
      sg::test::run_stereograsp(
          "track-eval --track " + ours + " --reference " + ref + " --no-bias --json", &out, &err),
      0);
  EXPECT_GT(nlohmann::json::parse(out)["lateral_mean_m"].get<double>(), 4e-3);
  EXPECT_EQ(sg::test::run_stereograsp(
                "track-eval --track " + ours + " --reference /nonexistent.csv", &out, &err),
            2);
  EXPECT_NE(err.find("cannot read /nonexistent.csv"), std::string::npos) << err;
  for (const std::string& f : {ref, ours, plot}) ::unlink(f.c_str());
}
