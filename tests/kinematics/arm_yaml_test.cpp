// Arm files: load, save/load round trip, exact modified -> standard D-H conversion.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "arm_files.hpp"

namespace {

namespace fs = std::filesystem;
using armfw::kMaxJoints;

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("sg_arm_" + std::to_string(::getpid()) + "_" + name);
}

TEST(ArmYaml, ShippedFilesLoadAndValidate) {
  const armfw::ArmConfig p = sg::test::shipped_arm("puma560");
  EXPECT_STREQ(p.arm_model, "puma560");
  EXPECT_FLOAT_EQ(p.joints[1].dh.a, 0.4318f);
  EXPECT_FLOAT_EQ(p.joints[2].dh.d, 0.15005f);
  const armfw::ArmConfig d = sg::test::shipped_arm("desktop6");
  EXPECT_STREQ(d.arm_model, "sg-desktop6");
  EXPECT_TRUE(armfw::validate(d).ok);
  EXPECT_FLOAT_EQ(d.tool.p[2], 0.06f);
}

TEST(ArmYaml, SaveLoadRoundTrip) {
  const armfw::ArmConfig a = sg::test::shipped_arm("desktop6");
  const fs::path f = temp_file("rt.yaml");
  sg::arm::save_arm_yaml(a, f.string());
  const armfw::ArmConfig b = sg::arm::load_arm_yaml(f.string());
  fs::remove(f);
  for (int i = 0; i < kMaxJoints; ++i) {
    EXPECT_EQ(a.joints[i].dh.a, b.joints[i].dh.a);
    EXPECT_EQ(a.joints[i].dh.alpha, b.joints[i].dh.alpha);
    EXPECT_EQ(a.joints[i].dh.d, b.joints[i].dh.d);
    EXPECT_EQ(a.joints[i].dh.theta_offset, b.joints[i].dh.theta_offset);
    EXPECT_EQ(a.joints[i].q_min, b.joints[i].q_min);
    EXPECT_EQ(a.joints[i].servo_us_per_rad, b.joints[i].servo_us_per_rad);
    EXPECT_EQ(a.joints[i].direction, b.joints[i].direction);
  }
  for (int i = 0; i < 3; ++i) EXPECT_EQ(a.tool.p[i], b.tool.p[i]);
  EXPECT_EQ(a.servo_rate_hz, b.servo_rate_hz);
  EXPECT_EQ(a.gripper_time_s, b.gripper_time_s);
}

TEST(ArmYaml, BadFilesGiveOneLineReasons) {
  EXPECT_THROW(sg::arm::load_arm_yaml("/nonexistent/arm.yaml"), std::runtime_error);
  const fs::path f = temp_file("bad.yaml");
  std::ofstream(f) << "%YAML:1.0\n---\nmodel: \"x\"\njoints:\n  - { a: 0.0 }\n";
  try {
    sg::arm::load_arm_yaml(f.string());
    ADD_FAILURE() << "accepted a file with one joint";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("joints"), std::string::npos) << e.what();
  }
  std::ofstream(f) << "%YAML:1.0\n---\nmodel: [unclosed\n";
  EXPECT_THROW(sg::arm::load_arm_yaml(f.string()), std::runtime_error);
  fs::remove(f);
}

// Craig's modified product Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i), written with Eigen.
Eigen::Isometry3d modified_fk(const sg::arm::DhRowD* rows, const double* q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kMaxJoints; ++i) {
    t = t * Eigen::AngleAxisd(rows[i].alpha, Eigen::Vector3d::UnitX()) *
        Eigen::Translation3d(rows[i].a, 0, 0) *
        Eigen::AngleAxisd(q[i] + rows[i].theta_offset, Eigen::Vector3d::UnitZ()) *
        Eigen::Translation3d(0, 0, rows[i].d);
  }
  return t;
}

TEST(ArmYaml, ModifiedConventionConvertsExactly) {
  // Values exactly representable in float, so the file's float storage loses nothing.
  const sg::arm::DhRowD mod[kMaxJoints] = {{0.125, 0.5, 0.25, 0.0},  {0.0625, -1.25, 0.0, 0.5},
                                           {0.375, 0.0, 0.125, 0.0}, {0.03125, -1.5, 0.4375, 0.0},
                                           {0.0, 1.5, 0.0, -0.25},   {0.0, -1.5, 0.0625, 0.0}};
  const fs::path f = temp_file("mod.yaml");
  {
    std::ofstream o(f);
    o << "%YAML:1.0\n---\nmodel: \"craig\"\nconvention: \"modified\"\njoints:\n";
    for (const auto& r : mod)
      o << "  - { a: " << r.a << ", alpha: " << r.alpha << ", d: " << r.d
        << ", theta_offset: " << r.theta_offset << ", q_min: -3.0, q_max: 3.0 }\n";
  }
  const armfw::ArmConfig c = sg::arm::load_arm_yaml(f.string());
  fs::remove(f);
  armfw::ArmModel<double> m;
  ASSERT_TRUE(m.load(c));
  std::mt19937_64 rng(7);
  double worst = 0;
  for (int k = 0; k < 1000; ++k) {
    double q[kMaxJoints];
    sg::test::random_joints(c, rng, q);
    const Eigen::Isometry3d ref = modified_fk(mod, q);
    const armfw::Transform<double> got = armfw::fk_flange(m, q);
    for (int r = 0; r < 3; ++r) {
      worst = std::max(worst, std::fabs(ref.translation()[r] - got.p[r]));
      for (int col = 0; col < 3; ++col)
        worst = std::max(worst, std::fabs(ref.linear()(r, col) - got.R[r][col]));
    }
  }
  // The base quaternion is stored in float: allow its rounding only.
  EXPECT_LT(worst, 1e-6);
}

TEST(ArmYaml, ModifiedToStandardIsExactInDouble) {
  sg::arm::DhRowD rows[kMaxJoints] = {{0.1, 0.3, 0.2, 0.1},  {0.2, -1.2, 0.0, 0.5},
                                      {0.3, 0.0, 0.1, 0.0},  {0.05, -1.5, 0.4, 0.0},
                                      {0.0, 1.5, 0.0, -0.2}, {0.0, -1.5, 0.07, 0.0}};
  const sg::arm::DhRowD mod[kMaxJoints] = {rows[0], rows[1], rows[2], rows[3], rows[4], rows[5]};
  double bp[3] = {0, 0, 0}, bq[4] = {1, 0, 0, 0};
  sg::arm::modified_to_standard(rows, bp, bq);
  const Eigen::Isometry3d base =
      Eigen::Translation3d(bp[0], bp[1], bp[2]) * Eigen::Quaterniond(bq[0], bq[1], bq[2], bq[3]);
  const double q[kMaxJoints] = {0.3, -0.2, 1.1, 0.4, -0.9, 2.0};
  Eigen::Isometry3d std_fk = base;
  for (int i = 0; i < kMaxJoints; ++i)
    std_fk = std_fk * Eigen::AngleAxisd(q[i] + rows[i].theta_offset, Eigen::Vector3d::UnitZ()) *
             Eigen::Translation3d(0, 0, rows[i].d) * Eigen::Translation3d(rows[i].a, 0, 0) *
             Eigen::AngleAxisd(rows[i].alpha, Eigen::Vector3d::UnitX());
  EXPECT_LT((std_fk.matrix() - modified_fk(mod, q).matrix()).cwiseAbs().maxCoeff(), 1e-14);
}

}  // namespace
