// Detection on real photos with known geometry: a crop of Oxford graf / boat img1 taught, then
// found in img2..img4; its centre and corners are checked against the dataset's ground-truth
// homography (computed independently of us). A frame without the target is not found.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "features/evaluation.hpp"
#include "generated_sequence.hpp"
#include "test_data.hpp"
#include "track/detect.hpp"

namespace st = sg::track;
namespace sf = sg::features;

namespace {

void expect_found_where_truth_says(const std::string& set, int img, sf::Model model,
                                   sf::Descriptor desc, double tol_px) {
  const std::string dir = "oxford-affine/" + set;
  const cv::Mat a = cv::imread(sg::test::data_path(dir + "/img1.png").string());
  const cv::Mat b =
      cv::imread(sg::test::data_path(dir + "/img" + std::to_string(img) + ".png").string());
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  const cv::Matx33d H =
      sf::read_homography(sg::test::data_path(dir + "/H1to" + std::to_string(img) + "p").string());
  const cv::Rect crop(a.cols / 2 - 150, a.rows / 2 - 120, 300, 240);
  st::TeachOptions to;
  to.descriptor = desc;
  st::DetectOptions o;
  o.model = model;
  st::TargetDetector det(st::teach(a, crop, to), o);
  const st::Detection d = det.detect(b);
  ASSERT_TRUE(d.found) << set << " img" << img << ": " << d.why;
  const st::Target& t = det.target();
  EXPECT_LT(cv::norm(d.centre - st::map_point(H, t.centre)), tol_px) << set << " img" << img;
  for (int i = 0; i < 4; ++i)
    EXPECT_LT(cv::norm(d.corners[i] - st::map_point(H, t.corners[i])), 2 * tol_px)
        << set << " img" << img << " corner " << i;
  EXPECT_GE(d.inliers, 20);
  EXPECT_GT(d.confidence, 0.3);
}

}  // namespace

TEST(DetectOxford, GrafViewpointHomographyFreak) {
  SG_REQUIRE_DATA("oxford-affine/graf");
  expect_found_where_truth_says("graf", 2, sf::Model::homography, sf::Descriptor::freak, 2.0);
  expect_found_where_truth_says("graf", 3, sf::Model::homography, sf::Descriptor::freak, 3.0);
}

TEST(DetectOxford, GrafAffineEq5WithSurf64Kdtrees) {
  SG_REQUIRE_DATA("oxford-affine/graf");
  // A 300 x 240 crop under 20 deg of viewpoint change is nearly affine.
  expect_found_where_truth_says("graf", 2, sf::Model::affine, sf::Descriptor::surf, 4.0);
}

TEST(DetectOxford, BoatZoomAndRotationAffine) {
  SG_REQUIRE_DATA("oxford-affine/boat");
  for (int img = 2; img <= 4; ++img)
    expect_found_where_truth_says("boat", img, sf::Model::affine, sf::Descriptor::freak, 2.0);
}

TEST(Detect, FrameWithoutTheTargetIsNotFound) {
  const auto seq = sg::test::generate_sequence(1);
  st::TargetDetector det(st::teach(seq.frames[0].image, seq.crop));
  for (const char* name : {"fruits", "building", "home", "starry_night"}) {
    cv::Mat other;
    cv::resize(sg::test::load_texture(name), other, cv::Size(640, 480));
    const st::Detection d = det.detect(other);
    EXPECT_FALSE(d.found) << name << ": found at " << d.centre << " with " << d.inliers;
    EXPECT_EQ(d.confidence, 0.0);
    EXPECT_FALSE(d.why.empty());
  }
}

TEST(Detect, RegionAndPyramidLevelFindTheSamePlace) {
  const auto seq = sg::test::generate_sequence(1, 30, 200);
  cv::Mat big;  // the target twice its taught size: level 1 sees it at about its taught size
  const cv::Mat& f0 = seq.frames[0].image;
  st::TargetDetector det(st::teach(f0, seq.crop));
  const st::Detection whole = det.detect(f0);
  ASSERT_TRUE(whole.found) << whole.why;
  EXPECT_LT(cv::norm(whole.centre - cv::Point2f(seq.centre(0))), 0.5);
  const cv::Rect region = seq.crop + cv::Point(-30, -30) + cv::Size(60, 60);
  const st::Detection in_region = det.detect(f0, region);
  ASSERT_TRUE(in_region.found) << in_region.why;
  EXPECT_LT(cv::norm(in_region.centre - cv::Point2f(seq.centre(0))), 0.5);
  cv::resize(f0, big, cv::Size(), 2, 2, cv::INTER_LINEAR);
  const st::Detection coarse = det.detect(big, {}, 1);
  ASSERT_TRUE(coarse.found) << coarse.why;
  const cv::Point2f truth(2 * seq.centre(0).x + 0.5, 2 * seq.centre(0).y + 0.5);
  EXPECT_LT(cv::norm(coarse.centre - truth), 1.5);
  EXPECT_NEAR(coarse.scale, 2.0, 0.05);
  EXPECT_THROW(det.detect(cv::Mat()), std::invalid_argument);
}
