#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "stereo/region_match.hpp"

namespace sg::stereo {
namespace {

// A smooth random texture and a copy shifted left by a sub-pixel disparity.
void make_pair(double disparity, cv::Mat& left, cv::Mat& right) {
  cv::RNG rng(7);
  cv::Mat noise(120, 200, CV_32F);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, {0, 0}, 1.5);
  cv::normalize(noise, left, 20, 230, cv::NORM_MINMAX);
  cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, -disparity, 0, 1, 0);
  cv::warpAffine(left, right, shift, left.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
}

}  // namespace

TEST(RegionMatch, FindsASubPixelDisparity) {
  cv::Mat l, r;
  make_pair(17.3, l, r);
  RegionMatchOptions o;
  o.min_disparity = 0;
  o.max_disparity = 40;
  const RegionMatcher m(l, r, o);
  for (cv::Point2f p : {cv::Point2f(100, 60), cv::Point2f(150.5f, 40.25f), cv::Point2f(60, 90)}) {
    const RegionMatch a = m.match(p);
    ASSERT_TRUE(a.ok()) << to_string(a.status);
    EXPECT_NEAR(a.disparity, 17.3, 0.15);
    EXPECT_NEAR(a.xr, p.x - 17.3, 0.15);
    EXPECT_GT(a.score, 0.95);
    EXPECT_GT(a.confidence, 0.3);
    EXPECT_GT(a.disparity_sigma, 0.0);
    const RegionMatch g = m.match(p, 16.0);  // search around a guess
    ASSERT_TRUE(g.ok());
    EXPECT_NEAR(g.disparity, 17.3, 0.15);
  }
}

TEST(RegionMatch, RejectsFlatBorderAndOutOfRangeQueries) {
  cv::Mat l, r;
  make_pair(10.0, l, r);
  l(cv::Rect(0, 0, 60, 60)).setTo(128);
  RegionMatchOptions o;
  o.max_disparity = 30;
  o.search_radius = 3;
  const RegionMatcher m(l, r, o);
  EXPECT_EQ(m.match({30, 30}).status, RegionStatus::flat);
  EXPECT_EQ(m.match({2, 100}).status, RegionStatus::border);
  // True disparity 10 lies outside 25 +- 3: the peak sits on the edge or scores low.
  const RegionMatch far = m.match({120, 80}, 25.0);
  EXPECT_FALSE(far.ok());
}

TEST(RegionMatch, LeftRightCheckRejectsOccludedPoints) {
  cv::Mat l, r;
  make_pair(12.0, l, r);
  // Paint a patch in the left image only: it has no counterpart in the right image.
  cv::RNG rng(3);
  cv::Mat patch(31, 31, CV_32F);
  rng.fill(patch, cv::RNG::UNIFORM, 0, 255);
  patch.copyTo(l(cv::Rect(85, 45, 31, 31)));
  RegionMatchOptions o;
  o.max_disparity = 40;
  o.min_score = -1.0;  // let the score pass, so only the consistency check can reject
  const RegionMatcher m(l, r, o);
  int rejected = 0;
  for (int y = 52; y <= 68; y += 4)
    for (int x = 92; x <= 108; x += 4) {
      const RegionMatch a = m.match(cv::Point2f(float(x), float(y)));
      if (!a.ok() || std::abs(a.disparity - 12.0) > 1.0) ++rejected;
    }
  EXPECT_GE(rejected, 20);  // of 25 points inside the patch
}

}  // namespace sg::stereo
