#include "camera/make_source.hpp"

#include "camera/files_source.hpp"
#include "test_data.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>

namespace {

using namespace std::chrono_literals;

class CountingSource final : public sg::camera::StereoSource {
 public:
  explicit CountingSource(int seed) : seed_(seed) {}
  std::optional<sg::camera::StereoFrame> next(std::chrono::milliseconds) override {
    sg::camera::StereoFrame f;
    f.index = static_cast<uint64_t>(seed_);
    return f;
  }
  std::string describe() const override { return "counting"; }

 private:
  int seed_;
};

TEST(MakeSource, UnknownBackendListsAvailable) {
  sg::camera::CameraConfig c;
  c.backend = "gopro";
  try {
    sg::camera::make_source(c, {{"sim", [](const sg::camera::CameraConfig&) { return nullptr; }}});
    FAIL();
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'gopro' unknown"), std::string::npos) << m;
    EXPECT_NE(m.find("libcamera"), std::string::npos) << m;
    EXPECT_NE(m.find("sim"), std::string::npos) << m;
  }
}

TEST(MakeSource, ExtraBackendReceivesConfig) {
  sg::camera::CameraConfig c;
  c.backend = "sim";
  c.seed = 42;
  auto src = sg::camera::make_source(c, {{"sim", [](const sg::camera::CameraConfig& cfg) {
                                            return std::make_unique<CountingSource>(cfg.seed);
                                          }}});
  ASSERT_NE(src, nullptr);
  EXPECT_EQ(src->describe(), "counting");
  EXPECT_EQ(src->next(0ms)->index, 42u);
}

TEST(MakeSource, BuiltinBackends) {
  sg::camera::CameraConfig c;
  c.backend = "v4l2";
  c.left = "/dev/sg-no-such-video";
  c.right = "/dev/sg-no-such-video-2";
  try {
    sg::camera::make_source(c);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'/dev/sg-no-such-video'"), std::string::npos) << e.what();
  }
  SG_REQUIRE_DATA("stereo-calib-opencv/left01.jpg");
  c = {};
  c.backend = "files";
  c.path = sg::test::data_path("stereo-calib-opencv").string();
  auto src = sg::camera::make_source(c);
  ASSERT_NE(dynamic_cast<sg::camera::FilesSource*>(src.get()), nullptr);
  EXPECT_TRUE(src->next(0ms).has_value());
}

}  // namespace
