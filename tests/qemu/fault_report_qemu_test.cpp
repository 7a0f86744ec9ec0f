// The fault report of the shipped image: armfw.elf boots with a fault record in its no-init RAM
// (as a fault handler leaves it before resetting the MCU) and must report it in the READY banner
// and the handshake. The record's symbol and layout are in firmware/board/stm32f4/fault_record.cpp.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "armlink.pb.h"
#include "link/arm_client.hpp"
#include "qemu_machine.hpp"

namespace {

using namespace std::chrono_literals;

// Address of a symbol in the ELF, 0 if nm cannot tell.
uint32_t symbol_address(const std::filesystem::path& elf, const std::string& name) {
  const std::string cmd = "arm-none-eabi-nm " + elf.string() + " 2>/dev/null";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return 0;
  std::array<char, 512> line;
  uint32_t addr = 0;
  while (std::fgets(line.data(), int(line.size()), p)) {
    char sym[256] = {0}, type = 0;
    unsigned a = 0;
    if (std::sscanf(line.data(), "%x %c %255s", &a, &type, sym) == 3 && name == sym) addr = a;
  }
  ::pclose(p);
  return addr;
}

TEST(FaultReportOnQemu, FaultBeforeTheResetIsReportedAtTheNextBoot) {
  std::filesystem::path elf;
  if (const std::string why = sg::test::guest_missing("armfw.elf", elf); !why.empty())
    GTEST_SKIP() << why;
  const uint32_t addr = symbol_address(elf, "armfw_fault_record");
  if (addr == 0)
    GTEST_SKIP() << "SKIPPED: arm-none-eabi-nm could not locate armfw_fault_record in " << elf;

  // {magic, kind = hard fault, pc, lr, cfsr, hfsr, check}
  uint32_t rec[7] = {0xFA017EC0u, 1, 0x08001234u, 0x08004321u, 0x00010000u, 0x40000000u, 0};
  rec[6] = ~(rec[0] ^ rec[1] ^ rec[2] ^ rec[3] ^ rec[4] ^ rec[5]);
  const auto file = std::filesystem::temp_directory_path() /
                    ("sg-fault-record-" + std::to_string(::getpid()) + ".bin");
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(rec), sizeof rec);
  char where[32];
  std::snprintf(where, sizeof where, "0x%08x", addr);

  {
    sg::test::QemuMachine m(
        elf, {"-device", "loader,file=" + file.string() + ",addr=" + where + ",force-raw=on"});
    sg::test::SerialRelay relay(m.serial_fd());
    const auto banner = relay.wait_ready(10s);
    ASSERT_TRUE(banner.has_value());
    EXPECT_EQ(banner->last_fault, uint32_t(armlink_FaultCode_FAULT_HARD_FAULT));
    sg::link::ArmClient arm(relay.pty_path());
    EXPECT_EQ(arm.connect().last_fault, uint32_t(armlink_FaultCode_FAULT_HARD_FAULT));
  }
  {
    rec[2] ^= 1;  // a record whose check word does not match is not a fault report
    std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(rec), sizeof rec);
    sg::test::QemuMachine m(
        elf, {"-device", "loader,file=" + file.string() + ",addr=" + where + ",force-raw=on"});
    sg::test::SerialRelay relay(m.serial_fd());
    const auto banner = relay.wait_ready(10s);
    ASSERT_TRUE(banner.has_value());
    EXPECT_EQ(banner->last_fault, 0u);
  }
  std::error_code ec;
  std::filesystem::remove(file, ec);
}

}  // namespace
