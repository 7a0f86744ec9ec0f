#include "camera/camera_config.hpp"
#include "test_data.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool executable(const fs::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && (st.st_mode & S_IXUSR) != 0;
}

class InstallLayout : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    prefix_ = fs::temp_directory_path() / ("sg_install_test_" + std::to_string(::getpid()));
    fs::remove_all(prefix_);
    const std::string cmd = std::string("\"") + SG_CMAKE_COMMAND + "\" --install \"" +
                            SG_BUILD_DIR + "\" --prefix \"" + prefix_.string() + "\" > \"" +
                            prefix_.string() + ".log\" 2>&1";
    status_ = std::system(cmd.c_str());
  }
  static void TearDownTestSuite() {
    fs::remove_all(prefix_);
    fs::remove(prefix_.string() + ".log");
  }
  void SetUp() override {
    ASSERT_EQ(status_, 0) << "cmake --install failed:\n" << slurp(prefix_.string() + ".log");
  }
  static fs::path prefix_;
  static int status_;
};
fs::path InstallLayout::prefix_;
int InstallLayout::status_ = -1;

TEST_F(InstallLayout, BinariesConfigArmsAndFlashTool) {
  EXPECT_TRUE(executable(prefix_ / "bin/stereograsp"));
  if (fs::exists(sg::test::bin_path("armfw-emu"))) {
    EXPECT_TRUE(executable(prefix_ / "bin/armfw-emu"));
  }
  EXPECT_TRUE(executable(prefix_ / "share/stereograsp/tools/flash"));
  for (const auto& e : fs::directory_iterator(sg::test::source_path("firmware/arms")))
    EXPECT_TRUE(fs::exists(prefix_ / "share/stereograsp/arms" / e.path().filename())) << e.path();
  EXPECT_TRUE(fs::exists(prefix_ / "share/doc/stereograsp/raspberry-pi.md"));
  // The sim camera's textures, found by the program relative to its prefix.
  for (const auto& e : fs::directory_iterator(sg::test::source_path("tools/assets/textures")))
    EXPECT_TRUE(fs::exists(prefix_ / "share/stereograsp/textures" / e.path().filename()))
        << e.path();
}

// The installed default configuration is one the camera code accepts.
TEST_F(InstallLayout, DefaultConfigIsValid) {
  const fs::path cfg = prefix_ / "etc/stereograsp/cell.yaml";
  ASSERT_TRUE(fs::exists(cfg));
  const sg::camera::CameraConfig c = sg::camera::load_camera_config(cfg);
  EXPECT_EQ(c.backend, "libcamera");
  EXPECT_FALSE(c.left.empty());
}

// The unit starts the installed binary with the installed configuration of this prefix.
TEST_F(InstallLayout, SystemdUnitPointsIntoThePrefix) {
  const std::string unit = slurp(prefix_ / "lib/systemd/system/stereograsp.service");
  ASSERT_FALSE(unit.empty());
  const std::string exec = "ExecStart=" + (prefix_ / "bin/stereograsp").string() +
                           " run --config " + (prefix_ / "etc/stereograsp/cell.yaml").string();
  EXPECT_NE(unit.find(exec), std::string::npos) << unit;
  EXPECT_EQ(unit.find("/usr/local"), std::string::npos) << "paths not rewritten for the prefix";
  EXPECT_NE(unit.find("[Install]"), std::string::npos);
}

}  // namespace
