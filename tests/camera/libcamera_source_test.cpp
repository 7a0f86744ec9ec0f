// What can be tested without a camera: selection, the missing-camera message, and the real
// libcamera camera manager reporting the cameras this machine has (on CI: none).
#include "camera/libcamera_source.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace {

using sg::camera::CameraInfo;
using sg::camera::find_camera;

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
  // The same camera by id twice, by index twice, and by index and id.
  for (const auto& [l, r] : {std::pair<std::string, std::string>{kTwo[1].id, kTwo[1].id},
                             {"0", "0"},
                             {"1", kTwo[1].id}}) {
    c.left = l;
    c.right = r;
    const std::string m = sg::camera::same_camera_message(c, kTwo);
    EXPECT_NE(m.find("name the same camera '" + kTwo[find_camera(l, kTwo)].id + "'"),
              std::string::npos)
        << l << " / " << r << ": " << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
  // Two cameras, or a missing one (reported as missing instead), are not "the same".
  c.left = "0";
  c.right = kTwo[1].id;
  EXPECT_EQ(sg::camera::same_camera_message(c, kTwo), "");
  c.right = "7";
  EXPECT_EQ(sg::camera::same_camera_message(c, kTwo), "");
  // One stereo module delivering both eyes is not a pair.
  c.layout = sg::camera::Layout::side_by_side;
  c.left = c.right = "0";
  EXPECT_EQ(sg::camera::same_camera_message(c, kTwo), "");

  // A bad configuration is refused before any camera is touched, naming the key.
  sg::camera::CameraConfig bad;
  bad.backend = "libcamera";
  bad.left = "cam";
  bad.right = "";  // layout pair needs both
  try {
    sg::camera::LibcameraSource src{bad};
    FAIL() << "opened " << src.describe();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("right is required with layout pair"), std::string::npos)
        << e.what();
  }
  bad.right = "cam2";
  bad.fps = -1;
  try {
    sg::camera::LibcameraSource src{bad};
    FAIL() << "opened " << src.describe();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("fps must be in (0, 1000]"), std::string::npos)
        << e.what();
  }
}

}  // namespace
