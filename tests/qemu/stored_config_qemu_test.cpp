// The configuration sector at boot: armfw.elf on QEMU with a record preloaded into flash
// sector 11 (0x080E0000, the store's second slot), in format 1 of core/config_record.hpp
// (what earlier firmware wrote; still read).
#include <gtest/gtest.h>
#include <pb_encode.h>

#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "armlink.pb.h"
#include "codec/crc32c.hpp"
#include "core/arm_config.hpp"
#include "core/config_wire.hpp"
#include "qemu_machine.hpp"

namespace {

using namespace std::chrono_literals;

// Header: magic "ACFG", format version 1, payload length, CRC-32C(payload), check word.
std::vector<uint8_t> config_record(const armfw::ArmConfig& cfg) {
  static armlink_ArmConfig wire;
  wire = armlink_ArmConfig_init_zero;
  armfw::config_to_wire(cfg, &wire);
  std::vector<uint8_t> payload(armlink_ArmConfig_size);
  pb_ostream_t os = pb_ostream_from_buffer(payload.data(), payload.size());
  EXPECT_TRUE(pb_encode(&os, armlink_ArmConfig_fields, &wire));
  payload.resize(os.bytes_written);
  const uint32_t magic = 0x47464341u, version = 1, length = uint32_t(payload.size());
  const uint32_t crc = armlink::crc32c(payload.data(), payload.size());
  const uint32_t words[4] = {magic, version | (length << 16), crc,
                             ~(magic ^ (version << 16) ^ length ^ crc)};
  std::vector<uint8_t> rec(sizeof words + payload.size());
  std::memcpy(rec.data(), words, sizeof words);
  std::memcpy(rec.data() + sizeof words, payload.data(), payload.size());
  return rec;
}

class StoredConfigOnQemu : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const std::string why = sg::test::guest_missing("armfw.elf", elf_); !why.empty())
      GTEST_SKIP() << why;
    file_ = std::filesystem::temp_directory_path() /
            ("sg-config-record-" + std::to_string(::getpid()) + ".bin");
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove(file_, ec);
  }

  // Boots the firmware with `record` in the configuration sector; returns the READY banner.
  armlink_HelloReply boot_with(const std::vector<uint8_t>& record) {
    std::ofstream(file_, std::ios::binary)
        .write(reinterpret_cast<const char*>(record.data()), std::streamsize(record.size()));
    sg::test::QemuMachine m(
        elf_, {"-device", "loader,file=" + file_.string() + ",addr=0x080E0000,force-raw=on"});
    sg::test::SerialRelay relay(m.serial_fd());
    auto banner = relay.wait_ready(10s);
    EXPECT_TRUE(banner.has_value());
    return banner.value_or(armlink_HelloReply(armlink_HelloReply_init_zero));
  }

  std::filesystem::path elf_, file_;
};

TEST_F(StoredConfigOnQemu, ValidRecordIsTheBootConfiguration) {
  armfw::ArmConfig cfg = armfw::default_arm_config();
  std::snprintf(cfg.arm_model, sizeof cfg.arm_model, "%s", "stored-in-sector11");
  const armlink_HelloReply b = boot_with(config_record(cfg));
  EXPECT_STREQ(b.arm_model, "stored-in-sector11");
}

TEST_F(StoredConfigOnQemu, CorruptRecordFallsBackToTheDefaults) {
  armfw::ArmConfig cfg = armfw::default_arm_config();
  std::snprintf(cfg.arm_model, sizeof cfg.arm_model, "%s", "stored-in-sector11");
  std::vector<uint8_t> rec = config_record(cfg);
  rec[rec.size() / 2] ^= 0x01;  // one bit in the payload: the CRC no longer matches
  const armlink_HelloReply b = boot_with(rec);
  EXPECT_STREQ(b.arm_model, armfw::default_arm_config().arm_model);
}

TEST_F(StoredConfigOnQemu, RecordOfAnotherFormatVersionIsIgnored) {
  armfw::ArmConfig cfg = armfw::default_arm_config();
  std::snprintf(cfg.arm_model, sizeof cfg.arm_model, "%s", "stored-in-sector11");
  std::vector<uint8_t> rec = config_record(cfg);
  rec[4] = 3;  // format version 3 (the firmware reads 1 and 2), consistent check word: refused
  uint32_t w[4];
  std::memcpy(w, rec.data(), sizeof w);
  w[3] = ~(w[0] ^ (3u << 16) ^ (w[1] >> 16) ^ w[2]);
  std::memcpy(rec.data(), w, sizeof w);
  const armlink_HelloReply b = boot_with(rec);
  EXPECT_STREQ(b.arm_model, armfw::default_arm_config().arm_model);
}

}  // namespace
