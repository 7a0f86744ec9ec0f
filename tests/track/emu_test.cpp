// Against station-emu with its camera: the camera calibration from motorised rotations
// (`stereograsp station calibrate-camera`) finds the TS16's transfer factor and the parallax of
// its camera 4.5 cm above the line of sight.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>

#include "emu_scene.hpp"
#include "track/camera_config.hpp"

namespace {

std::string tmp(const std::string& name) {
  return "/tmp/sg-track-emu-" + std::to_string(::getpid()) + "-" + name;
}

}  // namespace

TEST(EmuCalibration, CalibrateCameraFindsTransferFactorAndParallax) {
  const std::string scene = sg::test::write_rail_scene(tmp("still.yaml"));
  sg::test::StationEmu emu({"--scene", scene, "--seed", "3"}, true);
  std::string target_file = tmp("target.yaml"), camera_file = tmp("camera.yaml");
  {
    sg::station::TotalStation ts(emu.port);
    sg::station::CameraClient cam(emu.camera_socket);
    const sg::track::Target t = sg::test::teach_from_emulator(ts, cam);
    sg::track::save_target(t, target_file);
  }
  std::string out, err;
  ASSERT_EQ(sg::test::run_stereograsp("station --port " + emu.port + " calibrate-camera --target " +
                                          target_file + " --camera-socket " + emu.camera_socket +
                                          " -o " + camera_file + " --json",
                                      &out, &err),
            0)
      << err;
  const auto j = nlohmann::json::parse(out);
  const double fx = 320 / std::tan(15.5 / 2 * std::numbers::pi / 180);
  const double fy = 240 / std::tan(11.7 / 2 * std::numbers::pi / 180);
  const double s = j["distance_m"].get<double>();
  EXPECT_NEAR(s, std::sqrt(100 + 4 + 1.45 * 1.45) - 0.01, 0.01);  // to the target's face
  EXPECT_EQ(j["samples"].get<int>(), 25);
  EXPECT_NEAR(j["i_rad_per_px"].get<double>(), 2 / (fx + fy), 0.02 * 2 / (fx + fy));
  EXPECT_NEAR(j["k_v_px"].get<double>(), fy * 0.045 / s, 1.0);
  EXPECT_NEAR(j["k_h_px"].get<double>(), 0.0, 1.0);
  EXPECT_LT(j["linear_rms_px"].get<double>(), 1.0);
  EXPECT_NEAR(j["exact"]["fx_px"].get<double>(), fx, 0.01 * fx);
  EXPECT_NEAR(j["exact"]["fy_px"].get<double>(), fy, 0.01 * fy);
  EXPECT_LT(j["exact"]["rms_px"].get<double>(), 0.5);
  const sg::track::CameraConfig cfg = sg::track::load_camera_config(camera_file);
  EXPECT_TRUE(cfg.linear && cfg.exact);
  EXPECT_EQ(cfg.socket, emu.camera_socket);
  ::unlink(scene.c_str());
  ::unlink(target_file.c_str());
  ::unlink(camera_file.c_str());
}
