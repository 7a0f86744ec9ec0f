// Matching: SIMD Hamming against a bit-by-bit count, exact k-NN against OpenCV's BFMatcher, the
// ratio test and cross-check, and the approximate FLANN searches.
#include <gtest/gtest.h>

#include <opencv2/features2d.hpp>

#include "features/matching.hpp"

namespace sf = sg::features;

namespace {

cv::Mat random_bits(int rows, int bytes, int seed) {
  cv::Mat m(rows, bytes, CV_8U);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

// Copies of `src` rows with `flips` random bits flipped.
cv::Mat noisy_copy(const cv::Mat& src, int flips, int seed) {
  cv::Mat m = src.clone();
  cv::RNG rng(seed);
  for (int i = 0; i < m.rows; ++i)
    for (int f = 0; f < flips; ++f) {
      const int bit = rng.uniform(0, m.cols * 8);
      m.at<uchar>(i, bit / 8) ^= static_cast<uchar>(1u << (bit % 8));
    }
  return m;
}

}  // namespace

TEST(Hamming, DistanceEqualsBitCount) {
  const cv::Mat a = random_bits(50, 64, 1), b = random_bits(50, 64, 2);
  for (int bytes : {8, 16, 32, 61, 64})
    for (int i = 0; i < 50; ++i) {
      int ref = 0;
      for (int k = 0; k < bytes; ++k)
        for (int bit = 0; bit < 8; ++bit)
          ref += ((a.at<uchar>(i, k) ^ b.at<uchar>(i, k)) >> bit) & 1;
      ASSERT_EQ(sf::hamming_distance(a.ptr(i), b.ptr(i), bytes), ref);
    }
}

// The bounded distance is the distance wherever that is within the bound, and above the bound
// everywhere else (it may stop early, so only "above" is promised); rows of every length.
TEST(Hamming, BoundedDistanceIsExactUpToTheBound) {
  const cv::Mat a = random_bits(50, 64, 3), b = random_bits(50, 64, 4);
  int stopped_early = 0;
  for (int bytes : {8, 16, 30, 32, 61, 64})
    for (int i = 0; i < 50; ++i) {
      const int d = sf::hamming_distance(a.ptr(i), b.ptr(i), bytes);
      for (int bound : {0, d / 4, d / 2, d - 1, d, d + 1, 1000}) {
        const int got = sf::hamming_distance_bounded(a.ptr(i), b.ptr(i), bytes, bound);
        if (d <= bound) {
          ASSERT_EQ(got, d) << bytes << " bytes, bound " << bound;
        } else {
          ASSERT_GT(got, bound) << bytes << " bytes, bound " << bound;
          ASSERT_LE(got, d);
          stopped_early += got < d;
        }
      }
    }
  EXPECT_GT(stopped_early, 100);  // it does stop early, or it would save nothing
}

TEST(Hamming, Knn2EqualsOpenCvBruteForce) {
  const cv::Mat train = random_bits(700, 64, 3);
  const cv::Mat query = noisy_copy(train.rowRange(0, 300), 60, 4);
  std::vector<sf::Knn2> ours;
  sf::hamming_knn2(query, train, ours);
  std::vector<std::vector<cv::DMatch>> ref;
  cv::BFMatcher(cv::NORM_HAMMING).knnMatch(query, train, ref, 2);
  ASSERT_EQ(ours.size(), ref.size());
  for (size_t i = 0; i < ours.size(); ++i) {
    EXPECT_EQ(ours[i][0].distance, ref[i][0].distance);
    EXPECT_EQ(ours[i][1].distance, ref[i][1].distance);
    EXPECT_EQ(ours[i][0].trainIdx, static_cast<int>(i));  // 60 flips of 512: still the nearest
  }
  // 32-byte rows (ORB/BRISK-like widths) take the same path.
  const cv::Mat t32 = random_bits(100, 32, 5), q32 = noisy_copy(t32, 20, 6);
  std::vector<sf::Knn2> ours32;
  std::vector<std::vector<cv::DMatch>> ref32;
  sf::hamming_knn2(q32, t32, ours32);
  cv::BFMatcher(cv::NORM_HAMMING).knnMatch(q32, t32, ref32, 2);
  ASSERT_EQ(ours32.size(), ref32.size());
  for (size_t i = 0; i < ours32.size(); ++i) EXPECT_EQ(ours32[i][1].distance, ref32[i][1].distance);
}

TEST(Matching, RatioTestAndCrossCheckDropAmbiguousMatches) {
  const cv::Mat d2 = random_bits(200, 64, 7);
  cv::Mat d1 = noisy_copy(d2.rowRange(0, 100), 40, 8);
  // Row 0 of d1 becomes equidistant to two train rows: 5 and a copy of 5.
  cv::Mat d2b;
  cv::vconcat(d2, d2.row(5), d2b);
  d2.row(5).copyTo(d1.row(0));
  const auto m = sf::match_descriptors(d1, d2b, cv::NORM_HAMMING);
  for (const auto& x : m) EXPECT_NE(x.queryIdx, 0);  // ambiguous: rejected by the ratio test
  EXPECT_GE(m.size(), 95u);
  for (const auto& x : m) EXPECT_EQ(x.trainIdx, x.queryIdx);
  sf::MatchOptions no_ratio;
  no_ratio.ratio = 1.f;
  no_ratio.cross_check = false;
  EXPECT_EQ(sf::match_descriptors(d1, d2b, cv::NORM_HAMMING, no_ratio).size(), 100u);
}

TEST(Matching, FlannKdTreeAndLshFindTheTrueNeighbours) {
  cv::Mat train(600, 64, CV_32F), query;
  cv::RNG rng(9);
  rng.fill(train, cv::RNG::NORMAL, 0, 1);
  query = train.rowRange(0, 200).clone();
  cv::Mat noise(query.size(), CV_32F);
  rng.fill(noise, cv::RNG::NORMAL, 0, 0.05);
  query += noise;
  sf::MatchOptions approx;
  approx.method = sf::MatchMethod::flann;
  approx.cross_check = false;
  std::vector<sf::Knn2> nn;
  sf::knn2(query, train, cv::NORM_L2, approx, nn);
  int hits = 0;
  for (int i = 0; i < 200; ++i) hits += nn[i][0].trainIdx == i;
  EXPECT_GT(hits, 180);
  const cv::Mat bt = random_bits(600, 64, 10), bq = noisy_copy(bt.rowRange(0, 200), 30, 11);
  sf::knn2(bq, bt, cv::NORM_HAMMING, approx, nn);
  hits = 0;
  for (int i = 0; i < 200; ++i) hits += nn[i][0].trainIdx == i;
  EXPECT_GT(hits, 150);
}

TEST(Matching, EmptyAndMismatchedSets) {
  const cv::Mat a = random_bits(10, 64, 12);
  EXPECT_TRUE(sf::match_descriptors(a, cv::Mat(), cv::NORM_HAMMING).empty());
  EXPECT_TRUE(sf::match_descriptors(cv::Mat(), a, cv::NORM_HAMMING).empty());
  EXPECT_THROW(sf::match_descriptors(a, random_bits(10, 32, 13), cv::NORM_HAMMING),
               std::invalid_argument);
}

TEST(Hamming, OnePassCrossCheckEqualsTwoPasses) {
  const cv::Mat train = random_bits(500, 64, 14);
  const cv::Mat query = noisy_copy(random_bits(400, 64, 15), 0, 0);
  std::vector<sf::Knn2> fwd, ref_fwd, ref_bwd;
  std::vector<int> bwd;
  sf::hamming_knn2_cross(query, train, fwd, bwd);
  sf::hamming_knn2(query, train, ref_fwd);
  sf::hamming_knn2(train, query, ref_bwd);
  ASSERT_EQ(bwd.size(), 500u);
  for (size_t i = 0; i < fwd.size(); ++i) {
    EXPECT_EQ(fwd[i][0].distance, ref_fwd[i][0].distance);
    EXPECT_EQ(fwd[i][1].distance, ref_fwd[i][1].distance);
  }
  for (size_t j = 0; j < bwd.size(); ++j) {
    ASSERT_GE(bwd[j], 0);
    EXPECT_EQ(sf::hamming_distance(train.ptr(j), query.ptr(bwd[j]), 64), ref_bwd[j][0].distance);
  }
}
