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
    GTEST_SKIP() << "SKIPPED: " << elf << " not found (build the stm32f4 preset, or set SG_FIRMWARE_ELF)";
  const sg::test::GuestRun r = sg::test::run_semihosting_guest(elf, std::chrono::seconds(60));
  EXPECT_EQ(r.status, 0) << r.output;  // the number of failed checks; 100+ = never reached stage 2
  EXPECT_EQ(r.output.find("FAIL"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("PASS SysTick interrupts at 1 kHz"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("PASS fault reported after the reset"), std::string::npos) << r.output;
}

}  // namespace
