// `stereograsp handeye`, `stereograsp model create` and `stereograsp locate` end to end: the
// hand-eye file `handeye` writes is the one `locate` reads, the pose on a generated pair against
// its ground truth in both frames, and bad model / calibration / hand-eye files: one clear line,
// non-zero exit, no crash.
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

#include "calib/hand_eye_file.hpp"
#include "calib/handeye.hpp"
#include "geometry/rotation.hpp"
#include "locate/face_rectify.hpp"
#include "locate/workpiece_model.hpp"
#include "sim/default_rig.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"
#include "sim/workpiece_photo.hpp"
#include "sim/workpiece_reference.hpp"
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
                                     ("sg_locate_cli_" + std::to_string(getpid())));
    std::filesystem::create_directories(*dir_);
    const auto rig = sg::sim::default_rig();
    sg::calib::save_stereo_calibration(path("calib.yaml"), rig);
    // Arm poses and the board poses the camera would measure for them (the board 0.1 mm / 0.01
    // deg noisy), through `stereograsp handeye` into the file locate reads.
    *T_base_cam_ = cv::Affine3d(cv::Vec3d(CV_PI, 0, 0), cv::Vec3d(0.3, 0, 0.8));
    const cv::Affine3d T_gripper_board(cv::Vec3d(0, 0, 0.3), cv::Vec3d(0.01, -0.02, 0.05));
    std::vector<cv::Affine3d> arm, boards;
    cv::RNG rng(11);
    for (int i = 0; i < 12; ++i) {
      const cv::Affine3d T_base_gripper(
          cv::Vec3d(rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6)),
          cv::Vec3d(rng.uniform(0.2, 0.4), rng.uniform(-0.1, 0.1), rng.uniform(0.05, 0.2)));
      const cv::Affine3d noise(
          cv::Vec3d(rng.gaussian(1.7e-4), rng.gaussian(1.7e-4), rng.gaussian(1.7e-4)),
          cv::Vec3d(rng.gaussian(1e-4), rng.gaussian(1e-4), rng.gaussian(1e-4)));
      arm.push_back(T_base_gripper);
      boards.push_back(T_base_cam_->inv() * T_base_gripper * T_gripper_board * noise);
    }
    sg::calib::save_poses(path("arm_poses.yaml"), arm);
    sg::calib::save_poses(path("board_poses.yaml"), boards);
    const auto he = run("handeye --poses " + path("arm_poses.yaml") + " --board-poses " +
                        path("board_poses.yaml") + " -o " + path("handeye.yaml"));
    ASSERT_EQ(he.status, 0) << he.out;
    auto tex = std::make_shared<const sg::sim::TextureSet>();
    sg::sim::SceneOptions so;
    so.min_distance = 0.45;
    so.max_distance = 0.55;
    const auto scene = sg::sim::generate_scene(rig, *tex, so, 7001);
    for (const auto& o : scene.objects)
      if (o.workpiece) {
        *T_cam_obj_ = o.T_cam_obj;
        break;
      }
    const auto pair = sg::sim::StereoRenderer(rig, tex).render(scene, 0, 2);
    cv::imwrite(path("left.png"), pair.left);
    cv::imwrite(path("right.png"), pair.right);
  }
  static std::string path(const std::string& f) { return (*dir_ / f).string(); }
  static std::filesystem::path* dir_;
  static cv::Affine3d* T_base_cam_;  // the truth the hand-eye poses were made from
  static cv::Affine3d* T_cam_obj_;   // the scene's workpiece
};
std::filesystem::path* LocateCli::dir_ = nullptr;
cv::Affine3d* LocateCli::T_base_cam_ = new cv::Affine3d();
cv::Affine3d* LocateCli::T_cam_obj_ = new cv::Affine3d();

cv::Vec3d vec3(const nlohmann::json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}
cv::Matx33d rotation(const nlohmann::json& q) {
  return sg::geometry::rotation_from_wxyz(
      {q[0].get<double>(), q[1].get<double>(), q[2].get<double>(), q[3].get<double>()});
}

TEST_F(LocateCli, ModelCreateThenLocateJson) {
  const auto m = run("model create --sim-part -o " + path("model.yaml") + " --json", false);
  ASSERT_EQ(m.status, 0) << m.out;
  EXPECT_GT(nlohmann::json::parse(m.out)["keypoints"].get<int>(), 30);
  const auto r = run("locate --calib " + path("calib.yaml") + " --handeye " + path("handeye.yaml") +
                         " --model " + path("model.yaml") + " " + path("left.png") + " " +
                         path("right.png") + " --json",
                     false);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"rectify", "features", "match", "homography", "stereo", "pose", "total"})
    EXPECT_TRUE(j["timings_ms"].contains(k)) << k;
  // The part lies in plain view at 0.45-0.55 m: locate must find it, where it is.
  ASSERT_TRUE(j["found"].get<bool>()) << r.out;
  for (const char* k :
       {"position_cam", "quaternion_cam", "position_base", "quaternion_base", "grasp_base",
        "inliers", "reprojection_px", "lr_disagreement_px", "pose_source", "found_by"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["found_by"], "keypoints") << r.out;  // a textured face in plain view
  EXPECT_TRUE(j["rejected_reasons"].is_array());
  // The left and right aligned faces agree (RMS misfit to one pose, px) unless the pose came
  // from the fallback.
  if (j["pose_source"] != "left_face_and_stereo_points") {
    EXPECT_LE(j["lr_disagreement_px"].get<double>(), 0.5) << r.out;
  }
  const cv::Vec3d p_cam = vec3(j["position_cam"]);
  const cv::Matx33d R_cam = rotation(j["quaternion_cam"]);
  EXPECT_LT(cv::norm(p_cam - T_cam_obj_->translation()), 0.002) << r.out;
  EXPECT_LT(sg::geometry::rotation_angle_between(R_cam, T_cam_obj_->rotation()) * 180 / CV_PI, 1.0);
  // The base frame is the camera frame through the hand-eye file `handeye` wrote ...
  const sg::calib::HandEyeFile he = sg::calib::load_hand_eye(path("handeye.yaml"));
  const cv::Affine3d T_base_obj = he.T_base_cam * cv::Affine3d(R_cam, p_cam);
  EXPECT_LT(cv::norm(vec3(j["position_base"]) - T_base_obj.translation()), 1e-6);
  EXPECT_LT(
      sg::geometry::rotation_angle_between(rotation(j["quaternion_base"]), T_base_obj.rotation()),
      1e-6);
  // ... which is the true camera placement within the calibration's noise.
  EXPECT_LT(cv::norm(he.T_base_cam.translation() - T_base_cam_->translation()), 5e-4);
  EXPECT_LT(
      sg::geometry::rotation_angle_between(he.T_base_cam.rotation(), T_base_cam_->rotation()) *
          180 / CV_PI,
      0.05);
  EXPECT_GT(he.rms_mm, 0.0);
  EXPECT_FALSE(he.method.empty());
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
      // Locate options by their cell.yaml key: range, unit and name checked.
      {"--calib " + path("calib.yaml") + " --handeye " + path("handeye.yaml") + " --model " +
           path("model.yaml") + imgs + " --option ratio=1.5",
       "--option ratio=1.5: ratio must be in [0.1, 1], got 1.5"},
      {"--calib " + path("calib.yaml") + " --handeye " + path("handeye.yaml") + " --model " +
           path("model.yaml") + imgs + " --option same_point_m=3",
       "same_point_m: length '3'"},
      {"--calib " + path("calib.yaml") + " --handeye " + path("handeye.yaml") + " --model " +
           path("model.yaml") + imgs + " --option depth=1m",
       "depth is not a locate option"},
  };
  for (const auto& c : cases) {
    const auto r = run("locate " + c.args + " --json");
    EXPECT_NE(r.status, 0) << c.args;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << r.out;
    EXPECT_LT(std::count(r.out.begin(), r.out.end(), '\n'), 3) << r.out;
  }
  // --list-options: every key with its default.
  const auto list = run("locate --list-options", false);
  EXPECT_EQ(list.status, 0);
  EXPECT_NE(list.out.find("max_lr_disagreement_px"), std::string::npos) << list.out;
  EXPECT_NE(list.out.find("z_min_m"), std::string::npos) << list.out;
  const auto bad = run("model create --out " + path("x.yaml") + " --width 9in --height 60mm " +
                       path("left.png"));
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("width"), std::string::npos) << bad.out;
}

// The model's simulated views: from the cell's calibration and hand-eye (the suite's camera looks
// straight down, so its steepest view of the table is at the image corners, below 55 deg: tilts
// 35 and 55), given as tilts, or from a view angle; conflicting or bad values are one clear line.
TEST_F(LocateCli, ModelCreateChoosesTheViewsFromTheCell) {
  const auto cell =
      run("model create --sim-part -o " + path("cell_model.yaml") + " --calibration " +
              path("calib.yaml") + " --handeye " + path("handeye.yaml") + " --json",
          false);
  ASSERT_EQ(cell.status, 0) << cell.out;
  const auto j = nlohmann::json::parse(cell.out);
  const double view = j["max_view_angle_deg"].get<double>();
  EXPECT_GT(view, 30);  // the rig's corners: about 38 deg off the axis
  EXPECT_LT(view, 50);
  EXPECT_EQ(j["tilts_deg"].get<std::vector<double>>(), (std::vector<double>{35, 55}));
  const auto given = run("model create --sim-part -o " + path("tilt_model.yaml") +
                             " --tilts 20,40 --scales 1,0.5 --json",
                         false);
  ASSERT_EQ(given.status, 0) << given.out;
  const auto g = nlohmann::json::parse(given.out);
  EXPECT_EQ(g["tilts_deg"].get<std::vector<double>>(), (std::vector<double>{20, 40}));
  EXPECT_EQ(g["scales"].get<std::vector<double>>(), (std::vector<double>{1, 0.5}));
  EXPECT_FALSE(g.contains("max_view_angle_deg"));
  // Fewer views, fewer keypoints: the options reach the model.
  EXPECT_LT(g["keypoints"].get<int>(), j["keypoints"].get<int>());
  const auto steep =
      run("model create --sim-part -o " + path("steep_model.yaml") + " --max-view-angle 75 --json",
          false);
  ASSERT_EQ(steep.status, 0) << steep.out;
  EXPECT_EQ(nlohmann::json::parse(steep.out)["tilts_deg"].get<std::vector<double>>(),
            (std::vector<double>{35, 55, 70, 78}));
  const struct {
    std::string args, expect;
  } bad[] = {
      {"--tilts 35 --max-view-angle 60", "one of --tilts"},
      {"--calibration " + path("calib.yaml"), "--handeye go together"},
      {"--tilts 35,abc", "'abc' is not a number"},
      {"--tilts 35,95", "'95' is not a number in [1, 85]"},
      {"--scales 1,0", "'0' is not a number"},
      {"--max-view-angle 120", "[0, 90]"},
      {"--max-depth 1m", "--max-depth goes with --calibration"},
      {"--grasp-xyz 0,0,2abc", "need 3 comma-separated numbers"},
      {"--calibration " + path("calib.yaml") + " --handeye " + path("handeye.yaml") +
           " --max-depth 0.5m",
       "within 0.5"},
  };
  for (const auto& c : bad) {
    const auto r = run("model create --sim-part -o " + path("bad_model.yaml") + " " + c.args);
    EXPECT_EQ(r.status, 2) << c.args;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << ": " << r.out;
    EXPECT_LT(std::count(r.out.begin(), r.out.end(), '\n'), 3) << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(path("bad_model.yaml")));
}

// A photo of the face taken at an angle, its corners given: the model `model create --corners`
// writes is the one locate::rectified_view + build_model make in process; bad corners are one
// clear line and a non-zero exit.
TEST_F(LocateCli, ModelCreateFromCornersOfAPhoto) {
  const auto rig = sg::sim::default_rig();
  auto tex = std::make_shared<const sg::sim::TextureSet>();
  const sg::sim::WorkpieceSpec part{sg::sim::Shape::box, {0.09, 0.06, 0.03}, "box"};
  const sg::sim::SimScene scene = sg::sim::generate_scene(rig, *tex, {}, 31);
  const sg::sim::FacePhoto photo = sg::sim::photograph_face(tex, part, scene, 31);
  ASSERT_TRUE(cv::imwrite(path("photo.png"), photo.image));
  std::string corners;
  for (const auto& c : photo.corners) {
    if (!corners.empty()) corners += ',';
    corners += std::to_string(c.x);
    corners += ',';
    corners += std::to_string(c.y);
  }
  const auto m = run("model create -o " + path("photo_model.yaml") +
                         " --width 90mm --height 60mm --thickness 30mm --corners " + corners + " " +
                         path("photo.png") + " --json",
                     false);
  ASSERT_EQ(m.status, 0) << m.out;
  sg::locate::ModelSpec spec = sg::sim::sim_model_spec(part);
  const auto same = sg::locate::build_model(
      {sg::locate::rectified_view(cv::imread(path("photo.png")), photo.corners, 0.09, 0.06)}, spec);
  const int keypoints = nlohmann::json::parse(m.out)["keypoints"].get<int>();
  EXPECT_GT(keypoints, 30);
  EXPECT_NEAR(keypoints, same.size(), 2);  // corners printed with 6 decimals
  const auto bad =
      run("model create -o " + path("x.yaml") +
          " --width 90mm --height 60mm --corners 10,10,10,400,600,400,600,10 " + path("photo.png"));
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("not a convex quad"), std::string::npos) << bad.out;
  EXPECT_LT(std::count(bad.out.begin(), bad.out.end(), '\n'), 2) << bad.out;
  const auto both = run("model create -o " + path("x.yaml") + " --width 90mm --height 60mm " +
                        "--crop 0,0,50,50 --corners " + corners + " " + path("photo.png"));
  EXPECT_NE(both.status, 0);
  EXPECT_NE(both.out.find("without --crop"), std::string::npos) << both.out;
}

}  // namespace
