// armfw-selftest.elf (board bring-up checks, semihosting) on QEMU's netduinoplus2.
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "qemu_machine.hpp"

namespace {

TEST(BoardSelftestOnQemu, EveryBringUpCheckPassesAcrossAFaultReset) {
  std::filesystem::path elf;
  if (const std::string why = sg::test::guest_missing("armfw-selftest.elf", elf); !why.empty())
    GTEST_SKIP() << why;
  const sg::test::GuestRun r = sg::test::run_semihosting_guest(elf, std::chrono::seconds(60));
  EXPECT_EQ(r.status, 0) << r.output;  // the number of failed checks; 100+ = never reached stage 2
  EXPECT_EQ(r.output.find("FAIL"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("PASS SysTick interrupts at 1 kHz"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("PASS fault reported after the reset"), std::string::npos) << r.output;
}

}  // namespace

namespace {

// armfw-bench.elf solves the IK of 24 poses in float on the Cortex-M4 (every branch) and
// reports the largest FK(IK) position error it measured there.
TEST(KinematicsOnTheMcu, EveryIkBranchReproducesThePoseInFloat) {
  std::filesystem::path elf;
  if (const std::string why = sg::test::guest_missing("armfw-bench.elf", elf); !why.empty())
    GTEST_SKIP() << why;
  const sg::test::GuestRun r = sg::test::run_semihosting_guest(elf, std::chrono::seconds(120));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string key = "check ik_fk_residual_max_um_float ";
  const size_t at = r.output.find(key);
  ASSERT_NE(at, std::string::npos) << r.output;
  const double residual_um = std::stod(r.output.substr(at + key.size()));
  EXPECT_LT(residual_um, 100.0) << "FK(IK) must land within 1e-4 m in float on the MCU";
  EXPECT_NE(r.output.find("cost ik_all_branches_float reps=24"), std::string::npos) << r.output;
}

}  // namespace
