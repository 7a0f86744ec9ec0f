// The overview camera channel: frames from station-emu over its Unix socket show exactly what
// the telescope points at, at the time stamped in the frame (the same render made here from
// the frame's own pointing and time is identical), and the target appears where it should.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>
#include <tuple>

#include "emu_config.hpp"
#include "emu_renderer.hpp"
#include "emu_scene.hpp"
#include "overview_camera.hpp"
#include "sim/renderer.hpp"
#include "station/camera_client.hpp"
#include "station/station_error.hpp"
#include "station_emu_fixture.hpp"

namespace {

using namespace sg::station;
constexpr double kPi = std::numbers::pi;

TEST(EmuCamera, FramesShowWhereTheTelescopePointsWhenItPointsThere) {
  sg::test::StationEmu emu({}, true);
  TotalStation ts(emu.port);
  CameraClient cam(emu.camera_socket);
  const double hz = std::atan2(-2.0, 10.0) + 2 * kPi;  // at the default scene's target
  const double v = std::acos(-1.45 / std::sqrt(100 + 4 + 1.45 * 1.45));
  ASSERT_EQ(ts.make_positioning(hz, v), 0);
  const CameraFrame f = cam.grab();
  EXPECT_EQ(f.image.cols, 640);
  EXPECT_EQ(f.image.rows, 480);
  EXPECT_NEAR(f.header.hz_true, hz, 1e-9);
  EXPECT_NEAR(f.header.v_true, v, 1e-9);
  EXPECT_NEAR(f.header.hz, hz, 30e-6);  // the reading carries 0.3 mgon noise
  EXPECT_GT(f.header.t, 0.0);

  // Rendered here from the frame's own time and pointing: the same image, pixel for pixel.
  const sg::station_emu::EmuConfig cfg;
  const sg::station_emu::EmuScene scene(cfg);
  const sg::station_emu::OverviewCamera local(scene);
  const cv::Mat again = local.render(f.header.t, f.header.hz_true, f.header.v_true, f.header.index);
  EXPECT_EQ(cv::norm(f.image, again, cv::NORM_INF), 0.0);

  // The target (50 cm at 10.2 m: ~115 px wide) sits at the centre, ~10 px low: the camera is
  // 4.5 cm above the line of sight.
  cv::Mat grey;
  cv::cvtColor(f.image, grey, cv::COLOR_BGR2GRAY);
  cv::Scalar m_c, sd_c;
  cv::meanStdDev(grey(cv::Rect(300, 230, 40, 40)), m_c, sd_c);  // the textured target
  EXPECT_GT(sd_c[0], 10.0);

  // Pointed at the sky, the frame shows something else.
  ASSERT_EQ(ts.make_positioning(hz, 1.2), 0);
  const CameraFrame sky = cam.grab();
  EXPECT_GT(sky.header.index, f.header.index);
  EXPECT_GT(sky.header.t, f.header.t);
  EXPECT_GT(cv::norm(sky.image, f.image, cv::NORM_L1) / double(f.image.total()), 10.0);
}

// The emulator's own renderer (one view, precomputed rays, the target's region of interest)
// draws what host/sim's stereo renderer draws in its left view: same scene, same shading,
// textures, blur and noise seed, so the same image to float rounding.
TEST(EmuRenderer, MatchesHostSimRenderer) {
  sg::station_emu::EmuConfig cfg;
  cfg.script.keys = {{0.0, 0.0}, {10.0, 4.0}};
  const sg::station_emu::EmuScene scene(cfg);
  const cv::Matx33d K = sg::station_emu::overview_camera_matrix(cfg.camera);
  const cv::Size size(cfg.camera.width, cfg.camera.height);
  const cv::Mat D = cv::Mat::zeros(1, 5, CV_64F);
  const cv::Mat T = (cv::Mat_<double>(3, 1) << -0.01, 0, 0);
  const auto rig = sg::calib::make_stereo_calibration(size, cv::Mat(K), D, cv::Mat(K), D,
                                                      cv::Mat::eye(3, 3, CV_64F), T);
  const sg::sim::StereoRenderer sim(rig, std::make_shared<sg::sim::TextureSet>());
  const sg::station_emu::EmuRenderer fast(K, size);
  const double hz0 = std::atan2(-2.0, 10.0) + 2 * kPi;
  const double v0 = std::acos(-1.45 / std::sqrt(100 + 4 + 1.45 * 1.45));
  // On the target at the rail's start, following it at 5 s, and pointed up at the sky.
  for (const auto& [t, hz, v] :
       {std::tuple{0.0, hz0, v0}, std::tuple{5.0, 2 * kPi, v0 + 0.01}, std::tuple{1.0, hz0, 1.4}}) {
    const sg::sim::SimScene s = scene.seen_from_camera(t, hz, v);
    const cv::Mat a = sim.render(s, 7, 1).left, b = fast.render(s, 7);
    cv::Mat diff;
    cv::absdiff(a, b, diff);
    EXPECT_LE(cv::norm(diff, cv::NORM_INF), 1.0) << "t " << t;
    EXPECT_LT(cv::sum(diff)[0] / double(diff.total()), 0.01) << "t " << t;  // a rare 1-level flip
  }
}

// The emulator's renderer takes host/sim's textures: an unknown name is an error naming it, as
// there, never a silent substitute.
TEST(EmuRenderer, UnknownTextureIsAnError) {
  sg::station_emu::EmuConfig cfg;
  const sg::station_emu::EmuScene scene(cfg);
  const sg::station_emu::EmuRenderer r(sg::station_emu::overview_camera_matrix(cfg.camera),
                                       cv::Size(cfg.camera.width, cfg.camera.height));
  EXPECT_EQ(r.textures(), sg::sim::TextureSet().names());
  sg::sim::SimScene s = scene.seen_from_camera(0.0, 0.0, 1.4);
  s.table_texture = "no_such_texture";
  try {
    r.render(s, 1);
    FAIL() << "rendered an unknown texture";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_texture"), std::string::npos) << e.what();
  }
}

TEST(EmuCamera, MissingSocketIsAClearError) {
  try {
    CameraClient c("/tmp/sg-no-such-camera.sock");
    FAIL();
  } catch (const StationError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot connect"), std::string::npos);
  }
}

TEST(CameraFrame, HeaderRoundTripAndValidation) {
  CameraFrameHeader h;
  h.index = 42;
  h.t = 1.5;
  h.hz = 0.25;
  h.v = 1.5;
  h.hz_true = 0.2500001;
  h.v_true = 1.4999;
  h.width = 64;
  h.height = 48;
  h.payload_bytes = 64 * 48 * 3;
  auto b = encode_camera_header(h);
  const auto d = decode_camera_header(b.data(), nullptr);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->index, 42u);
  EXPECT_DOUBLE_EQ(d->hz_true, 0.2500001);
  EXPECT_EQ(d->payload_bytes, h.payload_bytes);
  h.payload_bytes += 1;
  b = encode_camera_header(h);
  std::string why;
  EXPECT_FALSE(decode_camera_header(b.data(), &why));
  EXPECT_NE(why.find("payload"), std::string::npos);
  b[0] = 'X';
  EXPECT_FALSE(decode_camera_header(b.data(), &why));
  const auto rq = encode_camera_request();
  EXPECT_TRUE(is_camera_request(rq.data()));
}

}  // namespace
