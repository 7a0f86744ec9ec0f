// The kinematic class check used at set-configuration.
#include <gtest/gtest.h>

#include <string>

#include "arm_files.hpp"
#include "core/kinematics/classify.hpp"

namespace {

using armfw::KinematicClass;

std::string refusal(const armfw::ArmConfig& c) {
  char reason[96];
  EXPECT_EQ(armfw::classify(c, reason, sizeof reason), KinematicClass::kUnsupported);
  return reason;
}

TEST(Classify, ShippedArmsAreSupported) {
  for (const char* arm : {"puma560", "desktop6"}) {
    char reason[96] = "x";
    EXPECT_EQ(armfw::classify(sg::test::shipped_arm(arm), reason, sizeof reason),
              KinematicClass::kOrthoParallelSphericalWrist)
        << arm;
    EXPECT_STREQ(reason, "");
  }
  EXPECT_EQ(armfw::classify(armfw::default_arm_config(), nullptr, 0),
            KinematicClass::kOrthoParallelSphericalWrist);
}

TEST(Classify, RefusesTablesOutsideTheClassWithAReason) {
  const armfw::ArmConfig good = sg::test::shipped_arm("puma560");
  armfw::ArmConfig c = good;
  c.joints[1].dh.alpha = 0.3f;
  EXPECT_NE(refusal(c).find("joints[1].alpha"), std::string::npos);
  c = good;
  c.joints[0].dh.alpha = 0.0f;
  EXPECT_NE(refusal(c).find("joints[0].alpha"), std::string::npos);
  c = good;
  c.joints[3].dh.a = 0.05f;
  EXPECT_NE(refusal(c).find("joints[3].a"), std::string::npos);
  c = good;
  c.joints[4].dh.d = 0.01f;
  EXPECT_NE(refusal(c).find("joints[4].d"), std::string::npos);
  c = good;
  c.joints[1].dh.a = 0.0f;
  EXPECT_NE(refusal(c).find("joints[1].a"), std::string::npos);
  c = good;
  c.joint_count = 5;
  EXPECT_NE(refusal(c).find("6 revolute"), std::string::npos);
  // A short buffer still gets a terminated, truncated reason.
  c = good;
  c.joints[2].dh.alpha = 1.0f;
  char tiny[8];
  EXPECT_EQ(armfw::classify(c, tiny, sizeof tiny), KinematicClass::kUnsupported);
  EXPECT_EQ(std::string(tiny).size(), 7u);
}

}  // namespace
