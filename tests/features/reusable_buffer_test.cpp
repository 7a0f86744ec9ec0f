// Buffers kept between calls: features::reuse() keeps its largest allocation, the SURF detector's
// buffers are not reallocated by a smaller image, and Extractor::reserve() (the one-time set-up
// of locate's constructor) leaves the results of every later extract() unchanged.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "features/extractor.hpp"
#include "features/reusable_buffer.hpp"
#include "features/surf.hpp"

namespace sf = sg::features;

namespace {

cv::Mat blobs(cv::Size size, int seed) {
  cv::Mat m(size, CV_8UC1);
  cv::RNG(seed).fill(m, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(m, m, {0, 0}, 2.5);
  cv::normalize(m, m, 0, 255, cv::NORM_MINMAX);
  return m;
}

}  // namespace

TEST(ReusableBuffer, KeepsTheLargestAllocation) {
  cv::Mat storage;
  cv::Mat a = sf::reuse(storage, 40, 30, CV_32F);
  ASSERT_EQ(a.size(), cv::Size(30, 40));
  EXPECT_TRUE(a.isContinuous());
  const uchar* data = storage.data;
  cv::Mat b = sf::reuse(storage, 20, 25, CV_32F);  // smaller: same memory
  EXPECT_EQ(b.size(), cv::Size(25, 20));
  EXPECT_TRUE(b.isContinuous());
  EXPECT_EQ(b.data, data);
  b.setTo(7.f);
  EXPECT_EQ(storage.at<float>(0, 499), 7.f);
  cv::Mat c = sf::reuse(storage, 50, 50, CV_32F);  // larger: grown
  EXPECT_EQ(c.size(), cv::Size(50, 50));
  EXPECT_GE(storage.cols, 2500);
  EXPECT_TRUE(sf::reuse(storage, 0, 10, CV_32F).empty());
}

TEST(ReusableBuffer, SurfDetectorKeepsItsBuffersForSmallerImages) {
  sf::SurfDetector det;
  det.reserve({400, 300});
  std::vector<cv::KeyPoint> kps;
  det.detect(blobs({200, 150}, 1), kps);
  const uchar* sum = det.integral().datastart;
  det.detect(blobs({180, 140}, 2), kps);
  EXPECT_EQ(det.integral().datastart, sum);
  EXPECT_EQ(det.integral().size(), cv::Size(181, 141));
  EXPECT_FALSE(kps.empty());
}

TEST(ReusableBuffer, ReserveLeavesExtractionUnchanged) {
  const cv::Mat big = blobs({480, 360}, 3), small = blobs({160, 120}, 4);
  for (auto [det, des] : {std::pair{sf::Detector::surf, sf::Descriptor::freak},
                          std::pair{sf::Detector::orb, sf::Descriptor::orb}}) {
    sf::Extractor plain = sf::make_extractor(det, des);
    sf::Extractor reserved = sf::make_extractor(det, des);
    reserved.reserve(big.size());
    for (const cv::Mat* img : {&big, &small, &big}) {
      const sf::Features a = plain.extract(*img), b = reserved.extract(*img);
      ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
      ASSERT_FALSE(a.keypoints.empty());
      for (size_t i = 0; i < a.keypoints.size(); ++i) {
        EXPECT_EQ(a.keypoints[i].pt, b.keypoints[i].pt);
        EXPECT_EQ(a.keypoints[i].size, b.keypoints[i].size);
      }
      EXPECT_EQ(cv::norm(a.descriptors, b.descriptors, cv::NORM_HAMMING), 0);
    }
  }
}
