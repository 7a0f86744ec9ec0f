// The multi-index hash (features/binary_index.hpp) against brute force on real image descriptors:
// SURF_FREAK (512 bits) and ORB (256 bits) of Oxford graf img1 (the index) and img2 (the queries).
// Stated recall: of the queries whose brute-force nearest neighbour passes Lowe's ratio test (0.8,
// the matches locate keeps), the index returns that same nearest neighbour for >= 95 % with probe
// radius 1; every distance it returns is the exact Hamming distance; every row within the
// guaranteed radius (32 substrings x 2 - 1 = 63 bits) is found. Bad input is rejected.
#include <gtest/gtest.h>

#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>

#include "features/binary_index.hpp"
#include "features/extractor.hpp"
#include "features/matching.hpp"
#include "test_data.hpp"

namespace sf = sg::features;

namespace {

struct Sets {
  cv::Mat train, query;
};

Sets graf_descriptors(sf::Detector det, sf::Descriptor des) {
  const cv::Mat a =
      cv::imread(sg::test::data_path("oxford-affine/graf/img1.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat b =
      cv::imread(sg::test::data_path("oxford-affine/graf/img2.png").string(), cv::IMREAD_GRAYSCALE);
  sf::ExtractorOptions o;
  o.max_keypoints = 3000;
  sf::Extractor ex = sf::make_extractor(det, des, o);
  return {ex.extract(a).descriptors, ex.extract(b).descriptors};
}

struct Recall {
  int ratio_queries = 0, same_nearest = 0;
  double candidates = 0;  // mean candidates a query (the index's k = all)
};

Recall recall(const Sets& s, int radius) {
  const sf::BinaryIndex index(s.train, {radius});
  std::vector<std::vector<cv::DMatch>> bf, ix;
  cv::BFMatcher(cv::NORM_HAMMING).knnMatch(s.query, s.train, bf, 2);
  index.knn(s.query, 2, ix);
  Recall r;
  for (size_t i = 0; i < bf.size(); ++i) {
    EXPECT_LE(ix[i].size(), 2u);
    for (const cv::DMatch& m : ix[i]) {
      // Exact distances, and never nearer than the true nearest neighbour.
      EXPECT_EQ(m.distance,
                static_cast<float>(sf::hamming_distance(s.query.ptr(static_cast<int>(i)),
                                                        s.train.ptr(m.trainIdx), s.train.cols)));
      EXPECT_GE(m.distance, bf[i][0].distance);
    }
    if (bf[i].size() < 2 || !(bf[i][0].distance < 0.8f * bf[i][1].distance)) continue;
    ++r.ratio_queries;
    if (!ix[i].empty() && ix[i][0].distance == bf[i][0].distance) ++r.same_nearest;
  }
  std::vector<std::vector<cv::DMatch>> all;
  index.knn(s.query, s.train.rows, all);
  for (const auto& a : all) r.candidates += static_cast<double>(a.size());
  r.candidates /= static_cast<double>(std::max(1, s.query.rows));
  return r;
}

}  // namespace

TEST(BinaryIndex, FreakNearestNeighboursAsBruteForce) {
  SG_REQUIRE_DATA("oxford-affine/graf");
  const Sets s = graf_descriptors(sf::Detector::surf, sf::Descriptor::freak);
  ASSERT_GT(s.train.rows, 1000);
  for (int radius : {0, 1, 2}) {
    const Recall r = recall(s, radius);
    std::printf(
        "FREAK %d x %d, %d tables, radius %d: nearest neighbour of %d / %d ratio-test queries "
        "(%.3f), %.0f candidates a query (%.1f %% of the rows)\n",
        s.query.rows, s.train.rows, sf::BinaryIndex(s.train).tables(), radius, r.same_nearest,
        r.ratio_queries, static_cast<double>(r.same_nearest) / r.ratio_queries, r.candidates,
        100.0 * r.candidates / s.train.rows);
    ASSERT_GT(r.ratio_queries, 200);
    if (radius == 1) {
      EXPECT_GE(r.same_nearest, 0.95 * r.ratio_queries);
    }
  }
}

TEST(BinaryIndex, OrbNearestNeighboursAsBruteForce) {
  SG_REQUIRE_DATA("oxford-affine/graf");
  const Sets s = graf_descriptors(sf::Detector::orb, sf::Descriptor::orb);
  const Recall r = recall(s, 1);
  std::printf(
      "ORB %d x %d, radius 1: nearest neighbour of %d / %d ratio-test queries, %.0f "
      "candidates a query\n",
      s.query.rows, s.train.rows, r.same_nearest, r.ratio_queries, r.candidates);
  ASSERT_GT(r.ratio_queries, 100);
  EXPECT_GE(r.same_nearest, 0.95 * r.ratio_queries);
}

TEST(BinaryIndex, FindsEveryRowWithinTheGuaranteedRadius) {
  // Rows 63 bits from a query (the pigeonhole bound of 32 substrings at radius 1) are always
  // candidates, however the flipped bits fall.
  cv::Mat train(500, 64, CV_8U);
  cv::RNG rng(3);
  rng.fill(train, cv::RNG::UNIFORM, 0, 256);
  cv::Mat query = train.clone();
  for (int i = 0; i < query.rows; ++i) {
    // Two flips in each of 31 substrings and one in the last: 63 bits, every substring within
    // radius 2, only the last within radius 1.
    for (int t = 0; t < 32; ++t)
      for (int f = 0; f < (t == 31 ? 1 : 2); ++f) query.at<uchar>(i, 2 * t + f) ^= 1;
  }
  const sf::BinaryIndex index(train, {1});
  ASSERT_EQ(index.tables(), 32);  // random bits: every substring balanced
  ASSERT_EQ(index.guaranteed_radius(), 63);
  std::vector<std::vector<cv::DMatch>> out;
  index.knn(query, 1, out);
  for (int i = 0; i < query.rows; ++i) {
    ASSERT_EQ(out[static_cast<size_t>(i)].size(), 1u);
    EXPECT_EQ(out[static_cast<size_t>(i)][0].trainIdx, i);
    EXPECT_EQ(out[static_cast<size_t>(i)][0].distance, 63.f);
  }
  // Radius 0 misses them all (no substring agrees exactly) unless a random row happens to.
  const sf::BinaryIndex exact(train, {0});
  exact.knn(query, 1, out);
  int found = 0;
  for (int i = 0; i < query.rows; ++i)
    found += !out[static_cast<size_t>(i)].empty() && out[static_cast<size_t>(i)][0].trainIdx == i;
  EXPECT_EQ(found, 0);
}

TEST(BinaryIndex, MatcherInterfaceAndBadInput) {
  cv::Mat train(50, 32, CV_8U);
  cv::RNG(4).fill(train, cv::RNG::UNIFORM, 0, 256);
  auto m = sf::make_binary_index_matcher(train);
  std::vector<std::vector<cv::DMatch>> out;
  m->knnMatch(train, out, 3);
  ASSERT_EQ(out.size(), 50u);
  for (int i = 0; i < 50; ++i) {
    ASSERT_FALSE(out[static_cast<size_t>(i)].empty());
    EXPECT_EQ(out[static_cast<size_t>(i)][0].trainIdx, i);
    EXPECT_EQ(out[static_cast<size_t>(i)][0].distance, 0.f);
  }
  EXPECT_THROW(sf::BinaryIndex(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(sf::BinaryIndex(cv::Mat(10, 8, CV_32F, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(sf::BinaryIndex(cv::Mat(10, 7, CV_8U, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(sf::BinaryIndex(train, {3}), std::invalid_argument);
  EXPECT_THROW(sf::BinaryIndex(train, {1, 0.0}), std::invalid_argument);
  const sf::BinaryIndex index(train);
  EXPECT_THROW(index.knn(cv::Mat(3, 16, CV_8U, cv::Scalar(0)), 2, out), std::invalid_argument);
  EXPECT_THROW(index.knn(train, 0, out), std::invalid_argument);
}
