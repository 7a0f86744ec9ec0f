// Workpiece model: metric keypoint positions, YAML round trip, and clear errors for bad files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <memory>

#include "calib/hand_eye_file.hpp"
#include "locate/workpiece_model.hpp"
#include "sim/workpiece_reference.hpp"

namespace {

std::string tmp(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("sg_locate_" + std::to_string(getpid()) + "_" + name))
      .string();
}

sg::locate::WorkpieceModel sim_model() {
  auto tex = std::make_shared<const sg::sim::TextureSet>();
  const sg::sim::WorkpieceSpec part;
  return sg::sim::build_sim_model(tex, part, sg::sim::sim_model_spec(part));
}

TEST(WorkpieceModel, KeypointsLieOnTheFaceInMetres) {
  const auto m = sim_model();
  ASSERT_GE(m.size(), 30);
  for (const auto& p : m.object_points) {
    EXPECT_LE(std::abs(p.x), m.face_width / 2 + 1e-6);
    EXPECT_LE(std::abs(p.y), m.face_height / 2 + 1e-6);
    EXPECT_NEAR(p.z, m.thickness / 2, 1e-6);
  }
  const auto c = m.face_corners();
  EXPECT_NEAR(c[1].x - c[0].x, m.face_width, 1e-6);
  EXPECT_NEAR(c[0].y - c[3].y, m.face_height, 1e-6);
}

TEST(WorkpieceModel, CropMapsToTheGivenSize) {
  // A textured square inside a larger image, cropped: keypoints map into [-w/2, w/2].
  cv::Mat img(300, 400, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::RNG rng(3);
  for (int i = 0; i < 300; ++i)
    cv::circle(img, {rng.uniform(110, 290), rng.uniform(60, 240)}, rng.uniform(2, 9),
               cv::Scalar::all(rng.uniform(0, 255)), cv::FILLED);
  sg::locate::ReferenceView v{img, cv::Rect(100, 50, 200, 200), {}};
  sg::locate::ModelSpec spec;
  spec.face_width = spec.face_height = 0.1;
  spec.tilts_deg.clear();
  const auto m = sg::locate::build_model({v}, spec);
  ASSERT_GE(m.size(), 8);
  for (const auto& p : m.object_points) {
    EXPECT_LE(std::abs(p.x), 0.05 + 1e-6);
    EXPECT_LE(std::abs(p.y), 0.05 + 1e-6);
  }
}

TEST(WorkpieceModel, YamlRoundTrip) {
  auto m = sim_model();
  m.T_obj_grasp = cv::Affine3d(cv::Vec3d(CV_PI, 0, 0), cv::Vec3d(0, 0, 0.01));
  const std::string path = tmp("model.yaml");
  sg::locate::save_model(path, m);
  const auto r = sg::locate::load_model(path);
  ASSERT_EQ(r.size(), m.size());
  EXPECT_EQ(r.detector, m.detector);
  EXPECT_EQ(r.descriptor, m.descriptor);
  EXPECT_DOUBLE_EQ(r.face_width, m.face_width);
  EXPECT_EQ(cv::norm(r.descriptors, m.descriptors, cv::NORM_INF), 0);
  for (int i = 0; i < m.size(); ++i) {
    EXPECT_FLOAT_EQ(r.keypoints[i].pt.x, m.keypoints[i].pt.x);
    EXPECT_FLOAT_EQ(r.object_points[i].y, m.object_points[i].y);
  }
  EXPECT_LT(cv::norm(cv::Mat(r.T_obj_grasp.matrix), cv::Mat(m.T_obj_grasp.matrix)), 1e-12);
  // The simulated views it was built with come back; a file without them leaves them unknown.
  ASSERT_TRUE(m.views_known);
  EXPECT_TRUE(r.views_known);
  EXPECT_EQ(r.view_tilts_deg, m.view_tilts_deg);
  EXPECT_EQ(r.view_scales, m.view_scales);
  EXPECT_EQ(r.view_tilts_deg, sg::locate::ModelSpec{}.tilts_deg);
  auto old = m;
  old.views_known = false;
  sg::locate::save_model(path, old);
  EXPECT_FALSE(sg::locate::load_model(path).views_known);
}

TEST(WorkpieceModel, BadFilesNameFileAndKey) {
  const std::string path = tmp("bad_model.yaml");
  {
    std::ofstream f(path);
    f << "%YAML:1.0\n---\nformat: stereograsp-workpiece-1\nname: x\n";
  }
  try {
    sg::locate::load_model(path);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find(path), std::string::npos) << w;
    EXPECT_NE(w.find("detector"), std::string::npos) << w;
  }
  EXPECT_THROW(sg::locate::load_model(tmp("does_not_exist.yaml")), std::runtime_error);
  {
    std::ofstream f(path);
    f << "this is : : not yaml [\n";
  }
  EXPECT_THROW(sg::locate::load_model(path), std::runtime_error);
}

TEST(WorkpieceModel, RejectsBadSpec) {
  sg::locate::ModelSpec spec;  // no size
  cv::Mat img(100, 100, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(sg::locate::build_model({{img, {}, {}}}, spec), std::invalid_argument);
  spec.face_width = spec.face_height = 0.05;  // a blank image has no keypoints
  EXPECT_THROW(sg::locate::build_model({{img, {}, {}}}, spec), std::invalid_argument);
}

TEST(HandEye, RoundTripAndRigidCheck) {
  sg::calib::HandEyeFile he;
  he.T_base_cam = cv::Affine3d(cv::Vec3d(0.1, -2.0, 0.3), cv::Vec3d(0.2, 0.0, 0.9));
  const std::string path = tmp("handeye.yaml");
  sg::calib::save_hand_eye(path, he);
  const auto r = sg::calib::load_hand_eye(path);
  EXPECT_LT(cv::norm(cv::Mat(r.T_base_cam.matrix), cv::Mat(he.T_base_cam.matrix)), 1e-12);
  {
    std::ofstream f(path);
    f << "%YAML:1.0\n---\nT_base_cam: !!opencv-matrix\n  rows: 4\n  cols: 4\n  dt: d\n"
         "  data: [ 2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 ]\n";
  }
  try {
    sg::calib::load_hand_eye(path);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("rigid"), std::string::npos) << e.what();
  }
}

}  // namespace
