// armfw-selftest.elf (board bring-up checks, semihosting) on QEMU's netduinoplus2.
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "qemu_machine.hpp"

namespace {

TEST(BoardSelftestOnQemu, EveryBringUpCheckPassesAcrossAFaultReset) {
  if (const std::string why = sg::test::qemu_missing(); !why.empty()) GTEST_SKIP() << why;
  const auto elf = sg::test::firmware_elf("armfw-selftest.elf");
  if (!std::filesystem::exists(elf))
    GTEST_SKIP() << "SKIPPED: " << elf
                 << " not found (build the stm32f4 preset, or set SG_FIRMWARE_ELF)";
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
  if (const std::string why = sg::test::qemu_missing(); !why.empty()) GTEST_SKIP() << why;
  const auto elf = sg::test::firmware_elf("armfw-bench.elf");
  if (!std::filesystem::exists(elf))
    GTEST_SKIP() << "SKIPPED: " << elf
                 << " not found (build the stm32f4 preset, or set SG_FIRMWARE_ELF)";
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
