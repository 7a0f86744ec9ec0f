// `sg-locate-accuracy` with the hand-eye: the generated hand-eye's error against the truth and the
// base-frame errors are in the JSON. With the true hand-eye the base frame is the camera frame
// moved rigidly, so its errors equal the camera frame's; with the generated one they differ by
// no more than the hand-eye's own error at the parts (triangle inequality).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "test_data.hpp"

namespace {

// The "all" row of surf_freak on two tuning scenes of the classic pool.
nlohmann::json all_row(const std::string& handeye) {
  const std::string cmd = sg::test::bin_path("sg-locate-accuracy").string() +
                          " --set tuning --pool classic --scenes 2 --empty 0 --methods surf_freak"
                          " --json --handeye " +
                          handeye + " 2>/dev/null";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {};
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = pclose(p);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << cmd;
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
