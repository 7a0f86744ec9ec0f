#include "camera/camera_config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace {

using sg::camera::CameraConfig;
using sg::camera::Layout;

CameraConfig parse(const std::string& yaml) {
  cv::FileStorage fs("%YAML:1.0\n" + yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  return sg::camera::read_camera_config(fs["camera"], "cell.yaml");
}

std::string error_of(const std::string& yaml) {
  try {
    parse(yaml);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(CameraConfig, ReadsEveryKey) {
  const CameraConfig c = parse(
      "camera:\n"
      "  backend: libcamera\n"
      "  layout: pair\n"
      "  width: 1280\n"
      "  height: 720\n"
      "  fps: 50\n"
      "  exposure_s: 0.004\n"
      "  analogue_gain: 2.5\n"
      "  max_skew_s: 0.001\n"
      "  left: \"/base/soc/i2c0mux/i2c@1/imx219@10\"\n"
      "  right: \"/base/soc/i2c0mux/i2c@0/imx219@10\"\n"
      "  grey: true\n");
  EXPECT_EQ(c.backend, "libcamera");
  EXPECT_EQ(c.layout, Layout::pair);
  EXPECT_EQ(c.width, 1280);
  EXPECT_EQ(c.height, 720);
  EXPECT_DOUBLE_EQ(c.fps, 50.0);
  EXPECT_DOUBLE_EQ(c.exposure_s, 0.004);
  EXPECT_DOUBLE_EQ(c.analogue_gain, 2.5);
  EXPECT_DOUBLE_EQ(c.max_skew_s, 0.001);
  EXPECT_EQ(c.left, "/base/soc/i2c0mux/i2c@1/imx219@10");
  EXPECT_EQ(c.right, "/base/soc/i2c0mux/i2c@0/imx219@10");
  EXPECT_TRUE(c.grey);
}

TEST(CameraConfig, DefaultsForOmittedKeys) {
  const CameraConfig c = parse("camera:\n  backend: files\n  path: pairs\n");
  const CameraConfig d;
  EXPECT_EQ(c.width, d.width);
  EXPECT_EQ(c.height, d.height);
  EXPECT_DOUBLE_EQ(c.fps, d.fps);
  EXPECT_DOUBLE_EQ(c.exposure_s, 0.0);
  EXPECT_FALSE(c.loop);
  EXPECT_EQ(c.path, "pairs");
}

TEST(CameraConfig, DeviceIndexAsInteger) {
  const CameraConfig c = parse("camera:\n  backend: v4l2\n  layout: side_by_side\n  left: 2\n");
  EXPECT_EQ(c.left, "2");
  EXPECT_EQ(c.layout, Layout::side_by_side);
}

TEST(CameraConfig, RejectsBadValuesNamingKeyAndFile) {
  EXPECT_NE(
      error_of("camera:\n  backend: files\n  path: p\n  fps: -1\n").find("cell.yaml: camera.fps"),
      std::string::npos);
  EXPECT_NE(error_of("camera:\n  backend: files\n  path: p\n  layout: diagonal\n")
                .find("camera.layout 'diagonal'"),
            std::string::npos);
  EXPECT_NE(error_of("camera:\n  backend: files\n  path: p\n  width: 640\n  height: 0\n")
                .find("width/height"),
            std::string::npos);
  EXPECT_NE(error_of("camera:\n  backend: files\n  path: p\n  exposure_s: 30\n").find("exposure_s"),
            std::string::npos);
  EXPECT_NE(error_of("camera:\n  backend: files\n  path: p\n  width: wide\n")
                .find("width must be a number"),
            std::string::npos);
  EXPECT_NE(error_of("camera:\n  backend: files\n").find("path is required"), std::string::npos);
  EXPECT_NE(error_of("camera:\n  backend: libcamera\n  left: a\n").find("right is required"),
            std::string::npos);
  EXPECT_NE(error_of("camera:\n  backend: v4l2\n  layout: side_by_side\n  left: 0\n  right: 1\n")
                .find("right must be empty"),
            std::string::npos);
  EXPECT_NE(error_of("other: 1\n").find("no `camera:` section"), std::string::npos);
}

TEST(CameraConfig, LoadFromFile) {
  const auto dir = std::filesystem::temp_directory_path() / "sg_camera_config_test";
  std::filesystem::create_directories(dir);
  const auto good = dir / "cell.yaml";
  std::ofstream(good) << "%YAML:1.0\ncamera:\n  backend: files\n  path: /tmp/pairs\n  loop: true\n";
  const CameraConfig c = sg::camera::load_camera_config(good);
  EXPECT_EQ(c.path, "/tmp/pairs");
  EXPECT_TRUE(c.loop);

  const auto bad = dir / "broken.yaml";
  std::ofstream(bad) << "%YAML:1.0\ncamera: [unclosed\n";
  try {
    sg::camera::load_camera_config(bad);
    FAIL() << "malformed YAML accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
  }
  EXPECT_THROW(sg::camera::load_camera_config(dir / "absent.yaml"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
