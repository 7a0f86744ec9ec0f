// Against station-emu with its camera: the camera calibration from motorised rotations
// (`stereograsp station calibrate-camera`) finds the TS16's transfer factor and the parallax of
// its camera 4.5 cm above the line of sight; the closed loop (`stereograsp track run`) follows
// the target along the rail and logs points on it; a station that stops answering ends the
// track with one line, the motors stopped as far as it answers, and the log closed.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <nlohmann/json.hpp>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <thread>
#include <vector>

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

namespace {

struct CsvRow {
  double t, hz, v, s, x, y, z;
  bool found;
};

std::vector<CsvRow> read_log(const std::string& path, std::string* header) {
  std::ifstream f(path);
  std::vector<CsvRow> rows;
  std::string line;
  std::getline(f, *header);
  while (std::getline(f, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    if (c.size() == 7) c.push_back("");  // a trailing empty field
    if (c.size() != 8) continue;
    auto num = [](const std::string& x) { return x.empty() ? NAN : std::stod(x); };
    rows.push_back(
        {num(c[0]), num(c[1]), num(c[2]), num(c[3]), num(c[4]), num(c[5]), num(c[6]), c[7] == "1"});
  }
  return rows;
}

// Teaches the target from the emulator's camera and writes a camera file naming its socket
// with the TS16's nominal model.
void prepare(const sg::test::StationEmu& emu, const std::string& target_file,
             const std::string& camera_file) {
  sg::station::TotalStation ts(emu.port);
  sg::station::CameraClient cam(emu.camera_socket);
  sg::track::save_target(sg::test::teach_from_emulator(ts, cam), target_file);
  std::ofstream(camera_file) << "%YAML:1.0\nsocket: \"" << emu.camera_socket
                             << "\"\nimage_size: [ 640, 480 ]\n"
                                "nominal: { fov_h_deg: 15.5, fov_v_deg: 11.7, offset_m: [ 0.0, "
                                "-0.045, 0.0 ] }\n";
}

}  // namespace

TEST(EmuLoop, KeepsTheMovingTargetOnTheCrosshairAndLogsItsTrack) {
  // Still for 1 s, then 0.25 m/s, a stop, 0.5 m/s (the speed at 10 m).
  const std::string scene = sg::test::write_rail_scene(
      tmp("moving.yaml"), "0.0, 0.0, 1.0, 0.0, 3.0, 0.5, 4.0, 0.5, 6.0, 1.5");
  sg::test::StationEmu emu({"--scene", scene, "--seed", "5"}, true);
  const std::string target_file = tmp("t.yaml"), camera_file = tmp("cam.yaml"),
                    log = tmp("log.csv");
  prepare(emu, target_file, camera_file);
  std::string out, err;
  if (std::getenv("SG_KEEP_LOG")) std::printf("log: %s\n", log.c_str());
  ASSERT_EQ(sg::test::run_stereograsp("track run --station " + emu.port + " --camera " +
                                          camera_file + " --target " + target_file + " --log " +
                                          log + " --duration 7 --json",
                                      &out, &err),
            0)
      << err;
  const auto j = nlohmann::json::parse(out);
  std::string header;
  const auto rows = read_log(log, &header);
  EXPECT_EQ(header, "t,hz,v,s,x,y,z,found");
  ASSERT_EQ(static_cast<int>(rows.size()), j["frames"].get<int>());
  EXPECT_GE(rows.size(), 15u);
  EXPECT_EQ(j["lost_events"].get<int>(), 0) << err;
  EXPECT_EQ(j["found"].get<int>(), j["frames"].get<int>());
  int points = 0;
  double y_last = -10;
  for (const CsvRow& r : rows) {
    if (!std::isfinite(r.x)) continue;
    ++points;
    // On the rail (the face is 1 cm in front of the target's centre line).
    EXPECT_NEAR(r.x, 9.99, 0.03) << "t " << r.t;
    EXPECT_NEAR(r.z, -1.45, 0.02) << "t " << r.t;
    EXPECT_GT(r.y, -2.05);
    EXPECT_LT(r.y, -0.4);
    EXPECT_GT(r.y, y_last - 0.02);  // the trolley only moves forward here
    y_last = r.y;
  }
  // A distance only with the target centred (LoopOptions::centred_px): at camera rate most
  // frames, at the few Hz of a loaded machine the stops and the steady stretches.
  EXPECT_GE(points, 5);
  EXPECT_GT(y_last, -1.0);  // it followed the target to near its end at 1.5 m
  if (!std::getenv("SG_KEEP_LOG"))
    for (const std::string& f : {scene, target_file, camera_file, log}) ::unlink(f.c_str());
}

// The point the loop logs is the one that was on the crosshair when the camera was calibrated
// (calibrate-camera takes the taught target there as the line of sight): aimed at the centre
// of the target's face, the log holds the face's centre, in Z too. The tools/demo --station of
// 9d9ab07 aimed at the box's centre instead (1 cm behind the face), whose line of sight,
// 8 deg below the horizon, crosses the face 1.4 mm above its centre: the "1.4 mm bias in Z on
// our side" of issue 16, which this test would have shown as 1.4 mm.
TEST(EmuLoop, StillTargetLogsTheFaceCentre) {
  const std::string scene = sg::test::write_rail_scene(tmp("still3.yaml"));
  sg::test::StationEmu emu({"--scene", scene, "--seed", "11"}, true);
  const std::string target_file = tmp("t3.yaml"), camera_file = tmp("cam3.yaml"),
                    log = tmp("log3.csv");
  {
    sg::station::TotalStation ts(emu.port);
    sg::station::CameraClient cam(emu.camera_socket);
    sg::track::save_target(sg::test::teach_from_emulator(ts, cam), target_file);
  }
  std::string out, err;
  ASSERT_EQ(sg::test::run_stereograsp("station --port " + emu.port + " calibrate-camera --target " +
                                          target_file + " --camera-socket " + emu.camera_socket +
                                          " -o " + camera_file + " --json",
                                      &out, &err),
            0)
      << err;
  ASSERT_EQ(sg::test::run_stereograsp("track run --station " + emu.port + " --camera " +
                                          camera_file + " --target " + target_file + " --log " +
                                          log + " --duration 4 --json",
                                      &out, &err),
            0)
      << err;
  std::string header;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (const CsvRow& r : read_log(log, &header)) {
    if (!std::isfinite(r.x)) continue;
    sum += Eigen::Vector3d(r.x, r.y, r.z);
    ++n;
  }
  ASSERT_GE(n, 5) << out;
  const Eigen::Vector3d d = sum / n - sg::test::rail_start_face_centre();
  // The calibration fixes the aim to ~0.04 px (0.2 mm at 10 m); 4 readings per point, 1 mm
  // each, across; the mean of >= 5 points.
  EXPECT_LT(std::abs(d.z()), 0.4e-3) << "dz " << d.z() * 1e3 << " mm over " << n << " points";
  EXPECT_LT(std::abs(d.y()), 0.4e-3) << "dy " << d.y() * 1e3 << " mm";
  EXPECT_LT(std::abs(d.x()), 0.6e-3) << "dx " << d.x() * 1e3 << " mm";
  for (const std::string& f : {scene, target_file, camera_file, log}) ::unlink(f.c_str());
}

TEST(EmuLoop, StationThatStopsAnsweringEndsTheTrackCleanly) {
  const std::string scene = sg::test::write_rail_scene(tmp("still2.yaml"));
  sg::test::StationEmu emu({"--scene", scene}, true);
  const std::string target_file = tmp("t2.yaml"), camera_file = tmp("cam2.yaml"),
                    log = tmp("log2.csv");
  prepare(emu, target_file, camera_file);
  std::string out, err;
  int status = -1;
  std::thread run([&] {
    status = sg::test::run_stereograsp("track run --station " + emu.port + " --camera " +
                                           camera_file + " --target " + target_file + " --log " +
                                           log + " --duration 30",
                                       &out, &err);
  });
  std::this_thread::sleep_for(std::chrono::seconds(2));
  emu.proc->signal(SIGSTOP);  // alive, but silent
  run.join();
  EXPECT_EQ(status, 1);
  // The instrument and its camera fall silent together: whichever is asked first times out.
  EXPECT_TRUE(err.find("no reply") != std::string::npos ||
              err.find("no frame in time") != std::string::npos)
      << err;
  EXPECT_NE(err.find("log closed"), std::string::npos) << err;
  std::string header;
  const auto rows = read_log(log, &header);
  EXPECT_EQ(header, "t,hz,v,s,x,y,z,found");
  EXPECT_GE(rows.size(), 2u);
  emu.proc->signal(SIGCONT);
  for (const std::string& f : {scene, target_file, camera_file, log}) ::unlink(f.c_str());
}
