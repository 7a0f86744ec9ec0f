// `sg-locate-accuracy` with the hand-eye: the generated hand-eye's error against the truth and the
// base-frame errors are in the JSON. With the true hand-eye the base frame is the camera frame
// moved rigidly, so its errors equal the camera frame's; with the generated one they differ by
// no more than the hand-eye's own error at the parts (triangle inequality). And the benchmark's
// hand-eye is the command's: its views through `stereograsp handeye --images` give the same pose.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <opencv2/imgcodecs.hpp>

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "calib/hand_eye_file.hpp"
#include "calib/handeye.hpp"
#include "generated_hand_eye.hpp"
#include "geometry/rotation.hpp"
#include "sim/default_rig.hpp"
#include "sim/renderer.hpp"
#include "test_data.hpp"

namespace {

// The command's output and exit status (stderr dropped).
std::string run(const std::string& cmd, int& status) {
  std::string out;
  FILE* p = popen((cmd + " 2>/dev/null").c_str(), "r");
  if (!p) return out;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = pclose(p);
  status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

// The "all" row of surf_freak on two tuning scenes of the classic pool.
nlohmann::json all_row(const std::string& handeye) {
  const std::string cmd = sg::test::bin_path("sg-locate-accuracy").string() +
                          " --set tuning --pool classic --scenes 2 --empty 0 --methods surf_freak"
                          " --json --handeye " +
                          handeye;
  int status = -1;
  const std::string out = run(cmd, status);
  EXPECT_EQ(status, 0) << cmd;
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
  if (!j.is_array()) return {};
  for (const auto& row : j)
    if (row.value("group", "") == "all") return row;
  return {};
}

TEST(LocateAccuracyTool, TrueHandEyeGivesTheCameraFrameErrors) {
  const nlohmann::json r = all_row("true");
  ASSERT_TRUE(r.is_object());
  ASSERT_GT(r.at("detected").get<int>(), 0);
  EXPECT_EQ(r.at("handeye"), "true");
  EXPECT_EQ(r.at("handeye_error_position_m").get<double>(), 0.0);
  EXPECT_NEAR(r.at("base_position_rms_m").get<double>(), r.at("position_rms_m").get<double>(),
              1e-9);
  EXPECT_NEAR(r.at("base_orientation_rms_deg").get<double>(),
              r.at("orientation_rms_deg").get<double>(), 1e-6);
}

TEST(LocateAccuracyTool, GeneratedHandEyeIsReportedInTheBaseFrame) {
  const nlohmann::json r = all_row("generated");
  ASSERT_TRUE(r.is_object());
  ASSERT_GT(r.at("detected").get<int>(), 0);
  EXPECT_EQ(r.at("handeye"), "generated");
  EXPECT_GE(r.at("handeye_views").get<int>(), 3);
  const double he_m = r.at("handeye_error_position_m").get<double>(),
               he_deg = r.at("handeye_error_rotation_deg").get<double>();
  EXPECT_GT(he_m, 0.0);  // estimated, not copied from the truth
  EXPECT_LT(he_m, 0.5e-3);
  EXPECT_LT(he_deg, 0.05);
  // The classic pool's parts lie 0.5-0.8 m from the camera (well within 1 m): the hand-eye moves
  // them by at most its translation error plus its rotation error times that lever arm.
  const double lever = he_m + he_deg * M_PI / 180 * 1.0;
  const double cam = r.at("position_rms_m").get<double>(),
               base = r.at("base_position_rms_m").get<double>();
  EXPECT_GT(base, 0.0);
  EXPECT_LE(base, cam + lever + 1e-9);
  EXPECT_GE(base, cam - lever - 1e-9);
  EXPECT_LE(std::abs(r.at("base_orientation_rms_deg").get<double>() -
                     r.at("orientation_rms_deg").get<double>()),
            he_deg + 1e-9);
  EXPECT_GE(r.at("base_position_max_m").get<double>(), base - 1e-12);
}

}  // namespace

TEST(LocateAccuracyTool, HandEyeIsTheCommands) {
  const auto rig = sg::sim::default_rig();
  const sg::sim::StereoRenderer renderer(rig, std::make_shared<const sg::sim::TextureSet>());
  const sg::tools::GeneratedHandEye he =
      sg::tools::generated_hand_eye(renderer, rig, sg::tools::true_base_cam(), 7001, 10);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("sg_locate_accuracy_he_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  sg::calib::save_stereo_calibration((dir / "calib.yaml").string(), rig);
  sg::calib::save_poses((dir / "arm_poses.yaml").string(), he.T_base_gripper);
  for (size_t i = 0; i < he.left.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "left%02zu.png", i);
    ASSERT_TRUE(cv::imwrite((dir / name).string(), he.left[i]));
  }
  int status = -1;
  run(sg::test::bin_path("stereograsp").string() + " handeye --calib " +
          (dir / "calib.yaml").string() + " --poses " + (dir / "arm_poses.yaml").string() +
          " --images '" + (dir / "left*.png").string() + "' --board 9x6 --square 25mm -o " +
          (dir / "handeye.yaml").string(),
      status);
  ASSERT_EQ(status, 0);
  const sg::calib::HandEyeFile f = sg::calib::load_hand_eye((dir / "handeye.yaml").string());
  // The same views the same way (grey as read from a PNG): the same solution.
  EXPECT_LT(cv::norm(f.T_base_cam.translation() - he.T_base_cam.translation()), 1e-9);
  EXPECT_LT(sg::geometry::rotation_angle_between(f.T_base_cam.rotation(), he.T_base_cam.rotation()),
            1e-9);
  EXPECT_EQ(f.method, he.result.chosen().method);
  std::filesystem::remove_all(dir);
}
