// Each Fast-Hessian step alone: integral image, box-filter responses (SIMD vs direct), layer
// sizes, non-maximum suppression, quadratic interpolation, keypoint budget.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "features/hessian.hpp"
#include "features/integral_image.hpp"
#include "features/surf.hpp"

namespace sf = sg::features;

namespace {
cv::Mat noise_image(int w, int h, int seed) {
  cv::Mat img(h, w, CV_8U);
  cv::RNG rng(seed);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  return img;
}
}  // namespace

TEST(IntegralImage, BoxSumsMatchDirectSums) {
  const cv::Mat img = noise_image(97, 61, 1);
  cv::Mat sum;
  sf::integral_image(img, sum);
  ASSERT_EQ(sum.type(), CV_32S);
  ASSERT_EQ(sum.size(), cv::Size(98, 62));
  cv::RNG rng(2);
  for (int n = 0; n < 200; ++n) {
    const int r0 = rng.uniform(0, 61), r1 = rng.uniform(r0, 62);
    const int c0 = rng.uniform(0, 97), c1 = rng.uniform(c0, 98);
    const int direct = static_cast<int>(cv::sum(img(cv::Range(r0, r1), cv::Range(c0, c1)))[0]);
    EXPECT_EQ(sf::box_sum(sum, r0, c0, r1, c1), direct);
  }
  int area = 0;
  EXPECT_EQ(sf::box_sum_clipped(sum, -5, -5, 3, 4, area), sf::box_sum(sum, 0, 0, 3, 4));
  EXPECT_EQ(area, 12);
}

TEST(IntegralImage, RejectsWrongType) {
  cv::Mat sum;
  EXPECT_THROW(sf::integral_image(cv::Mat(), sum), std::invalid_argument);
  EXPECT_THROW(sf::integral_image(cv::Mat(10, 10, CV_32F, cv::Scalar(0)), sum),
               std::invalid_argument);
  EXPECT_THROW(sf::integral_image(cv::Mat(10, 10, CV_8UC3, cv::Scalar(0)), sum),
               std::invalid_argument);
}

TEST(Hessian, FilterSizesFollowThePaper) {
  const int expected[3][4] = {{9, 15, 21, 27}, {15, 27, 39, 51}, {27, 51, 75, 99}};
  for (int o = 0; o < 3; ++o)
    for (int l = 0; l < 4; ++l) EXPECT_EQ(sf::surf_filter_size(o, l), expected[o][l]);
}

TEST(Hessian, LayerEqualsDirectResponseForEveryStep) {
  const cv::Mat img = noise_image(203, 151, 3);
  cv::Mat sum;
  sf::integral_image(img, sum);
  for (int L : {9, 15, 27, 51})
    for (int step : {1, 2, 4}) {
      sf::ResponseLayer layer;
      sf::hessian_layer(sum, L, step, layer);
      const int b = (L - 1) / 2;
      ASSERT_FALSE(layer.valid.empty());
      EXPECT_GE(layer.valid.x * step, b);
      EXPECT_LE((layer.valid.x + layer.valid.width - 1) * step + b + 1, img.cols);
      for (int i = layer.valid.y; i < layer.valid.y + layer.valid.height; i += 3)
        for (int j = layer.valid.x; j < layer.valid.x + layer.valid.width; ++j) {
          bool lap = false;
          const float ref = sf::hessian_at(sum, L, j * step, i * step, &lap);
          ASSERT_NEAR(layer.det.at<float>(i, j), ref, 1e-4f * (1.f + std::abs(ref)))
              << "L=" << L << " step=" << step << " at " << j << "," << i;
          ASSERT_EQ(layer.laplacian.at<unsigned char>(i, j), lap ? 1 : 0);
        }
      // Outside the valid area the layer is zero.
      EXPECT_EQ(layer.det.at<float>(0, 0), 0.f);
    }
}

TEST(Hessian, BrightBlobGivesPositiveDeterminantAtItsCentre) {
  cv::Mat img(101, 101, CV_8U, cv::Scalar(20));
  cv::circle(img, {50, 50}, 4, cv::Scalar(220), cv::FILLED);
  cv::Mat sum;
  sf::integral_image(img, sum);
  bool lap = true;
  const float centre = sf::hessian_at(sum, 15, 50, 50, &lap);
  EXPECT_GT(centre, 0.f);
  EXPECT_FALSE(lap);  // bright blob: Dxx + Dyy < 0
  EXPECT_GT(centre, sf::hessian_at(sum, 15, 56, 50));
  EXPECT_GT(centre, sf::hessian_at(sum, 15, 50, 44));
}

namespace {
// Three layers holding a quadratic bump with its peak at (px, py, ps) in sample/layer units.
void bump_layers(float px, float py, float ps, sf::ResponseLayer l[3]) {
  for (int k = 0; k < 3; ++k) {
    l[k].filter_size = 9 + 6 * k;
    l[k].step = 2;
    l[k].det.create(21, 21, CV_32F);
    l[k].laplacian = cv::Mat(21, 21, CV_8U, cv::Scalar(1));
    l[k].valid = cv::Rect(2, 2, 17, 17);
    for (int y = 0; y < 21; ++y)
      for (int x = 0; x < 21; ++x) {
        const float dx = x - px, dy = y - py, ds = static_cast<float>(k) - ps;
        l[k].det.at<float>(y, x) = 1000.f - 8.f * dx * dx - 5.f * dy * dy - 30.f * ds * ds;
      }
  }
}
}  // namespace

TEST(FastHessian, NonMaximumSuppressionFindsTheSinglePeak) {
  sf::ResponseLayer l[3];
  bump_layers(10.3f, 7.8f, 1.1f, l);
  std::vector<sf::ScaleSpaceExtremum> e;
  sf::find_extrema(l[0], l[1], l[2], 100.f, e);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].x, 10);
  EXPECT_EQ(e[0].y, 8);
  e.clear();
  sf::find_extrema(l[0], l[1], l[2], 2000.f, e);  // above the peak: nothing
  EXPECT_TRUE(e.empty());
}

TEST(FastHessian, QuadraticFitRecoversSubSampleAndSubScalePeak) {
  sf::ResponseLayer l[3];
  bump_layers(10.3f, 7.8f, 1.2f, l);
  cv::KeyPoint kp;
  ASSERT_TRUE(sf::refine_extremum(l[0], l[1], l[2], {10, 8}, 0, kp));
  EXPECT_NEAR(kp.pt.x, 10.3f * 2, 1e-3);  // step 2
  EXPECT_NEAR(kp.pt.y, 7.8f * 2, 1e-3);
  EXPECT_NEAR(kp.size, 15.f + 0.2f * 6.f, 1e-3);  // between 15 and 21
  EXPECT_NEAR(kp.response, 1000.f, 1e-2);
  EXPECT_EQ(kp.class_id, 1);
}

TEST(FastHessian, BudgetKeepsTheStrongestSpreadOverTheImage) {
  std::vector<cv::KeyPoint> kps;
  // 400 strong keypoints crowded in one corner, 100 weaker ones spread everywhere.
  cv::RNG rng(5);
  for (int i = 0; i < 400; ++i)
    kps.emplace_back(cv::Point2f(rng.uniform(0.f, 50.f), rng.uniform(0.f, 50.f)), 9.f, -1.f,
                     1000.f + static_cast<float>(i));
  for (int i = 0; i < 100; ++i)
    kps.emplace_back(cv::Point2f(rng.uniform(0.f, 400.f), rng.uniform(0.f, 400.f)), 9.f, -1.f,
                     10.f + static_cast<float>(i));
  sf::select_keypoints(kps, 100, {400, 400});
  ASSERT_EQ(kps.size(), 100u);
  int outside_corner = 0;
  for (const auto& k : kps) outside_corner += (k.pt.x > 50.f || k.pt.y > 50.f);
  EXPECT_GT(outside_corner, 40);  // a pure top-100 would hold none
  std::vector<cv::KeyPoint> few(kps.begin(), kps.begin() + 10);
  sf::select_keypoints(few, 100, {400, 400});
  EXPECT_EQ(few.size(), 10u);
}

TEST(FastHessian, RejectsBadImages) {
  sf::SurfDetector det;
  std::vector<cv::KeyPoint> kps;
  EXPECT_THROW(det.detect(cv::Mat(), kps), std::invalid_argument);
  EXPECT_THROW(det.detect(cv::Mat(20, 20, CV_8U, cv::Scalar(0)), kps), std::invalid_argument);
  EXPECT_THROW(det.detect(cv::Mat(100, 100, CV_16U, cv::Scalar(0)), kps), std::invalid_argument);
  det.detect(cv::Mat(sf::surf_min_image_side(), sf::surf_min_image_side(), CV_8U, cv::Scalar(9)),
             kps);
  EXPECT_TRUE(kps.empty());  // flat image: no blobs
}
