// `stereograsp model create` and `stereograsp locate` end to end: JSON keys on a generated pair,
// and bad model / calibration / hand-eye files: one clear line, non-zero exit, no crash.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "sim/default_rig.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"
#include "target/hand_eye.hpp"
#include "test_data.hpp"

namespace {

struct CliResult {
  int status = -1;
  std::string out;
};

CliResult run(const std::string& args, bool with_stderr = true) {
  const std::string cmd = sg::test::bin_path("stereograsp").string() + " " + args +
                          (with_stderr ? " 2>&1" : " 2>/dev/null");
  CliResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

class LocateCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: ctest runs each test in its own process, possibly in parallel.
    dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                     ("sg_target_cli_" + std::to_string(getpid())));
    std::filesystem::create_directories(*dir_);
    const auto rig = sg::sim::default_rig();
    sg::calib::save_stereo_calibration(path("calib.yaml"), rig);
    sg::target::HandEye he;
    he.T_base_cam = cv::Affine3d(cv::Vec3d(CV_PI, 0, 0), cv::Vec3d(0.3, 0, 0.8));
    sg::target::save_hand_eye(path("handeye.yaml"), he);
    auto tex = std::make_shared<const sg::sim::TextureSet>();
    sg::sim::SceneOptions so;
    so.min_distance = 0.45;
    so.max_distance = 0.55;
    const auto scene = sg::sim::generate_scene(rig, *tex, so, 7001);
    const auto pair = sg::sim::StereoRenderer(rig, tex).render(scene, 0, 2);
    cv::imwrite(path("left.png"), pair.left);
    cv::imwrite(path("right.png"), pair.right);
  }
  static std::string path(const std::string& f) { return (*dir_ / f).string(); }
  static std::filesystem::path* dir_;
};
std::filesystem::path* LocateCli::dir_ = nullptr;

TEST_F(LocateCli, ModelCreateThenLocateJson) {
  const auto m = run("model create --sim-part --out " + path("model.yaml") + " --json", false);
  ASSERT_EQ(m.status, 0) << m.out;
  EXPECT_GT(nlohmann::json::parse(m.out)["keypoints"].get<int>(), 30);
  const auto r = run("locate --calib " + path("calib.yaml") + " --handeye " + path("handeye.yaml") +
                         " --model " + path("model.yaml") + " " + path("left.png") + " " +
                         path("right.png") + " --json",
                     false);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("found"));
  for (const char* k : {"rectify", "features", "match", "homography", "stereo", "pose", "total"})
    EXPECT_TRUE(j["timings_ms"].contains(k)) << k;
  if (j["found"].get<bool>()) {
    for (const char* k : {"position_cam", "quaternion_cam", "position_base", "quaternion_base",
                          "grasp_base", "inliers", "reprojection_px"})
      EXPECT_TRUE(j.contains(k)) << k;
    EXPECT_EQ(j["quaternion_cam"].size(), 4u);
    const double z = j["position_cam"][2].get<double>();
    EXPECT_GT(z, 0.4);
    EXPECT_LT(z, 0.7);
  } else {
    const std::string reason = j["reason"].get<std::string>();
    EXPECT_TRUE(reason == "no_match" || reason == "too_few_inliers" || reason == "ambiguous" ||
                reason == "out_of_depth_range")
        << reason;
  }
}

TEST_F(LocateCli, BadFilesGiveOneClearLine) {
  ASSERT_EQ(run("model create --sim-part --out " + path("model.yaml"), false).status, 0);
  {
    std::ofstream f(path("broken_model.yaml"));
    f << "%YAML:1.0\n---\nformat: stereograsp-workpiece-1\nname: x\n";
  }
  {
    std::ofstream f(path("broken_calib.yaml"));
    f << "%YAML:1.0\n---\nimage_width: 640\n";
  }
  const std::string imgs = " " + path("left.png") + " " + path("right.png");
  struct Case {
    std::string args, expect;
  } cases[] = {
      {"--calib " + path("calib.yaml") + " --handeye " + path("handeye.yaml") + " --model " +
           path("broken_model.yaml") + imgs,
       "broken_model.yaml"},
      {"--calib " + path("calib.yaml") + " --handeye " + path("handeye.yaml") + " --model " +
           path("missing.yaml") + imgs,
       "missing.yaml"},
      {"--calib " + path("broken_calib.yaml") + " --handeye " + path("handeye.yaml") + " --model " +
           path("model.yaml") + imgs,
       "broken_calib.yaml"},
      {"--calib " + path("calib.yaml") + " --handeye " + path("broken_calib.yaml") + " --model " +
           path("model.yaml") + imgs,
       "T_base_cam"},
      {"--calib " + path("calib.yaml") + " --handeye " + path("handeye.yaml") + " --model " +
           path("model.yaml") + " " + path("nope.png") + " " + path("right.png"),
       "nope.png"},
  };
  for (const auto& c : cases) {
    const auto r = run("locate " + c.args + " --json");
    EXPECT_NE(r.status, 0) << c.args;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << r.out;
    EXPECT_LT(std::count(r.out.begin(), r.out.end(), '\n'), 3) << r.out;
  }
  const auto bad = run("model create --out " + path("x.yaml") + " --width 9in --height 60mm " +
                       path("left.png"));
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("width"), std::string::npos) << bad.out;
}

}  // namespace
