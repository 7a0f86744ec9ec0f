// The taught target: features of the crop, the YAML round trip, and the refusals (empty crop,
// a crop outside the photo, a featureless crop).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>

#include "generated_sequence.hpp"
#include "track/target.hpp"

namespace st = sg::track;

TEST(Target, TeachStoresCropCornersCentreAndFeaturesInPhotoPixels) {
  const auto seq = sg::test::generate_sequence(1);
  const cv::Mat photo = seq.frames[0].image;
  const st::Target t = st::teach(photo, seq.crop);
  EXPECT_EQ(t.image_size, photo.size());
  EXPECT_GE(t.keypoints.size(), 20u);
  EXPECT_EQ(t.descriptors.rows, static_cast<int>(t.keypoints.size()));
  EXPECT_EQ(t.descriptors.type(), CV_8U);  // FREAK
  EXPECT_FLOAT_EQ(t.corners[0].x, seq.crop.x - 0.5f);
  EXPECT_FLOAT_EQ(t.corners[2].y, seq.crop.y + seq.crop.height - 0.5f);
  EXPECT_FLOAT_EQ(t.centre.x, seq.crop.x + 0.5f * (seq.crop.width - 1));
  for (const cv::KeyPoint& k : t.keypoints) EXPECT_TRUE(seq.crop.contains(k.pt)) << k.pt;
}

TEST(Target, YamlRoundTripKeepsEverything) {
  const auto seq = sg::test::generate_sequence(1);
  st::TeachOptions o;
  o.descriptor = sg::features::Descriptor::surf;
  const st::Target t = st::teach(seq.frames[0].image, seq.crop, o);
  const std::string path = "/tmp/sg-track-target-" + std::to_string(::getpid()) + ".yaml";
  st::save_target(t, path);
  const st::Target u = st::load_target(path);
  std::remove(path.c_str());
  EXPECT_EQ(u.descriptor, sg::features::Descriptor::surf);
  EXPECT_EQ(u.crop, t.crop);
  EXPECT_EQ(u.centre, t.centre);
  ASSERT_EQ(u.keypoints.size(), t.keypoints.size());
  EXPECT_EQ(u.keypoints[3].pt, t.keypoints[3].pt);
  EXPECT_EQ(cv::norm(u.descriptors, t.descriptors, cv::NORM_INF), 0.0);
}

TEST(Target, RefusesEmptyOutsideAndFeaturelessCrops) {
  const auto seq = sg::test::generate_sequence(1);
  const cv::Mat photo = seq.frames[0].image;
  EXPECT_THROW(st::teach(photo, cv::Rect(10, 10, 0, 40)), st::TeachError);
  EXPECT_THROW(st::teach(photo, cv::Rect(600, 400, 100, 100)), st::TeachError);
  const cv::Mat flat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  try {
    st::teach(flat, cv::Rect(100, 100, 200, 200));
    FAIL() << "a featureless crop was taught";
  } catch (const st::TeachError& e) {
    EXPECT_NE(std::string(e.what()).find("has 0 features, needs at least 20"), std::string::npos)
        << e.what();
  }
}

TEST(Target, LoadNamesMissingAndMalformedFiles) {
  EXPECT_THROW(st::load_target("/nonexistent/target.yaml"), std::runtime_error);
  const std::string path = "/tmp/sg-track-bad-" + std::to_string(::getpid()) + ".yaml";
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs("%YAML:1.0\ndetector: surf\n", f);
  std::fclose(f);
  try {
    st::load_target(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing 'descriptor'"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}
