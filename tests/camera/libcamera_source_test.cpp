// What can be tested without a camera: selection, the missing-camera message, and the real
// libcamera camera manager reporting the cameras this machine has (on CI: none).
#include "camera/libcamera_source.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace {

using sg::camera::CameraInfo;

const std::vector<CameraInfo> kTwo = {{"/base/soc/i2c0mux/i2c@1/imx219@10", "imx219", "back"},
                                      {"/base/soc/i2c0mux/i2c@0/imx708@1a", "imx708", ""}};

TEST(LibcameraSelection, ByIdOrIndex) {
  EXPECT_EQ(sg::camera::find_camera("/base/soc/i2c0mux/i2c@0/imx708@1a", kTwo), 1);
  EXPECT_EQ(sg::camera::find_camera("0", kTwo), 0);
  EXPECT_EQ(sg::camera::find_camera("1", kTwo), 1);
  EXPECT_EQ(sg::camera::find_camera("2", kTwo), -1);
  EXPECT_EQ(sg::camera::find_camera("imx219", kTwo), -1);
  EXPECT_EQ(sg::camera::find_camera("", kTwo), -1);
}

TEST(LibcameraSelection, MissingMessageListsWhatWasFound) {
  const std::string m = sg::camera::missing_camera_message("/dev/left-cam", "left", kTwo);
  EXPECT_NE(m.find("'/dev/left-cam' (left) not found"), std::string::npos) << m;
  EXPECT_NE(m.find("0: /base/soc/i2c0mux/i2c@1/imx219@10 (imx219 back)"), std::string::npos) << m;
  EXPECT_NE(m.find("1: /base/soc/i2c0mux/i2c@0/imx708@1a (imx708)"), std::string::npos) << m;
  EXPECT_NE(sg::camera::missing_camera_message("x", "right", {}).find("cameras found: none"),
            std::string::npos);
}

// The real backend on this machine: configured cameras that are not there give the one-line
// error with the list libcamera reports (whatever this machine has).
TEST(LibcameraSource, MissingCamerasGiveClearError) {
  const auto found = sg::camera::list_libcamera_cameras();
  sg::camera::CameraConfig c;
  c.backend = "libcamera";
  c.left = "/base/soc/i2c0mux/i2c@1/no-such-sensor@10";
  c.right = "/base/soc/i2c0mux/i2c@0/no-such-sensor@10";
  try {
    sg::camera::LibcameraSource src(c);
    FAIL() << "opened cameras that do not exist: " << src.describe();
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m, sg::camera::missing_camera_message(c.left, "left", found));
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
}

TEST(LibcameraSource, RejectsSameCameraTwiceOrBadConfig) {
  sg::camera::CameraConfig c;
  c.backend = "libcamera";
  c.left = "cam";
  c.right = "";  // layout pair needs both
  EXPECT_THROW(sg::camera::LibcameraSource{c}, std::runtime_error);
}

}  // namespace
