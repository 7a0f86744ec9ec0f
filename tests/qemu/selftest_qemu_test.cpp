// armfw-selftest.elf (board bring-up checks, semihosting) on QEMU's netduinoplus2.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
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
  // -icount as tools/mcu-cost runs it: guest time is instructions, so the costs are counts.
  const sg::test::GuestRun r = sg::test::run_semihosting_guest(
      elf, std::chrono::seconds(120), {"-icount", "shift=0,align=off,sleep=off"});
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string key = "check ik_fk_residual_max_um_float ";
  const size_t at = r.output.find(key);
  ASSERT_NE(at, std::string::npos) << r.output;
  const double residual_um = std::stod(r.output.substr(at + key.size()));
  EXPECT_LT(residual_um, 100.0) << "FK(IK) must land within 1e-4 m in float on the MCU";
  EXPECT_NE(r.output.find("cost ik_all_branches_float reps=24"), std::string::npos) << r.output;

  // The real-time budget of issue 13 on the STM32F4 at 168 MHz, in QEMU's instruction counts at
  // the planning figure of 1.5 cycles per instruction (tools/mcu-cost, BENCHMARKS.md): the full
  // IK with the branch choice within 50 us, every control tick (telemetry included, the ticks
  // that check a MoveToPose too) within 20 % of the 1 ms period, and the MoveToPose command
  // itself (decode, pre-grasp IK, joint-move plan) within one period.
  constexpr double kCpi = 1.5, kMhz = 168;
  auto us = [&](double instructions) { return instructions * kCpi / kMhz; };
  auto field = [&](const std::string& name, const char* what) -> double {
    const std::string line = "cost " + name + " ";
    const size_t a = r.output.find(line);
    if (a == std::string::npos) return -1;
    const size_t b = r.output.find(std::string(" ") + what + "=", a);
    return b == std::string::npos ? -1 : std::stod(r.output.substr(b + std::strlen(what) + 2));
  };
  const double ik = field("ik_all_branches_and_choice_float", "max");
  ASSERT_GT(ik, 0) << r.output;
  EXPECT_LE(us(ik), 50.0) << "IK, all branches + choice";
  int ticks = 0;
  for (size_t c = r.output.find("cost control_tick_"); c != std::string::npos;
       c = r.output.find("cost control_tick_", c + 1)) {
    const std::string name = r.output.substr(c + 5, r.output.find(' ', c + 5) - c - 5);
    EXPECT_LE(us(field(name, "max")), 200.0) << name << ": worst tick above 20 % of 1 ms";
    ++ticks;
  }
  EXPECT_GE(ticks, 7) << r.output;
  EXPECT_GT(field("control_tick_grasp_check", "max"), 0) << "the MoveToPose check ran no tick";
  EXPECT_LE(us(field("move_to_pose_command", "max")), 1000.0);
}

}  // namespace
