// Real photos of a textured object held in a scene: OpenCV's sample pair box.png (the box
// alone) and box_in_scene.png (the box among other objects, turned and smaller), from Debian's
// opencv-doc package or $SG_DATA_DIR/opencv-samples. No ground truth ships with them, so the
// test asks for a consensus that is large and geometrically sound, inside the scene, and for
// nothing in a photo without the box. Skips visibly when the images are absent.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>

#include "test_data.hpp"
#include "track/detect.hpp"

namespace fs = std::filesystem;
namespace st = sg::track;

namespace {

fs::path sample(const std::string& name) {
  for (const fs::path& dir :
       {sg::test::data_path("opencv-samples"), fs::path("/usr/share/doc/opencv-doc/examples/data"),
        fs::path("/usr/share/opencv4/samples/data")})
    if (fs::exists(dir / name)) return dir / name;
  return {};
}

}  // namespace

TEST(DetectOpenCvSamples, BoxFoundInTheSceneAndNowhereElse) {
  const fs::path box = sample("box.png"), scene = sample("box_in_scene.png");
  if (box.empty() || scene.empty())
    GTEST_SKIP() << "SKIPPED: OpenCV's box.png / box_in_scene.png not found (install opencv-doc "
                    "or put them in $SG_DATA_DIR/opencv-samples)";
  const cv::Mat b = cv::imread(box.string()), s = cv::imread(scene.string());
  ASSERT_FALSE(b.empty());
  ASSERT_FALSE(s.empty());
  st::DetectOptions o;
  o.model = sg::features::Model::homography;
  st::TargetDetector det(st::teach(b, cv::Rect(0, 0, b.cols, b.rows)), o);
  const st::Detection d = det.detect(s);
  ASSERT_TRUE(d.found) << d.why;
  EXPECT_GE(d.inliers, 20);
  for (const cv::Point2f& c : d.corners)
    EXPECT_TRUE(cv::Rect(-20, -20, s.cols + 40, s.rows + 40).contains(c)) << c;
  EXPECT_GT(d.scale, 0.4);
  EXPECT_LT(d.scale, 1.5);
  const cv::Mat other =
      cv::imread(sg::test::source_path("tools/assets/textures/fruits.jpg").string());
  ASSERT_FALSE(other.empty());
  const st::Detection none = det.detect(other);
  EXPECT_FALSE(none.found);
}
