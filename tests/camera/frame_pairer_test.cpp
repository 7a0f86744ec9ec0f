#include "camera/frame_pairer.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace {

using sg::camera::FramePairer;
using sg::camera::TimedFrame;

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kPeriod = 33'333'333;  // 30 Hz

TimedFrame frame(int64_t t, int tag) {
  return {cv::Mat(1, 1, CV_32S, cv::Scalar(tag)), t};
}
int tag(const TimedFrame& f) {
  return f.image.at<int>(0, 0);
}

// Two free-running 30 Hz sensors, right 1.5 ms behind left, +-0.3 ms jitter: every frame pairs
// with its own partner, in order.
TEST(FramePairer, PairsFreeRunningSensorsInOrder) {
  FramePairer p(kPeriod / 2, 4 * kMs);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int64_t> jitter(-300'000, 300'000);
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < 100; ++i) {
    const int64_t t = 1'000'000'000 + i * kPeriod;
    // Completion order alternates, as two camera threads would deliver.
    if (i % 2) {
      p.push_left(frame(t + jitter(rng), i));
      p.push_right(frame(t + 1500 * 1000 + jitter(rng), i));
    } else {
      p.push_right(frame(t + 1500 * 1000 + jitter(rng), i));
      p.push_left(frame(t + jitter(rng), i));
    }
    while (auto pr = p.pop()) pairs.emplace_back(tag(pr->left), tag(pr->right));
  }
  ASSERT_EQ(pairs.size(), 100u);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(pairs[static_cast<std::size_t>(i)], std::make_pair(i, i));
  EXPECT_EQ(p.stats().skew_warnings, 0u);
  EXPECT_LE(p.stats().max_abs_skew_ns, 2100 * 1000);
  EXPECT_GE(p.stats().max_abs_skew_ns, 900 * 1000);
}

// The right sensor drops frame 5: left frame 5 is discarded, 6.. still pair with their partners.
TEST(FramePairer, DroppedFrameOnOneSideDoesNotShiftPairs) {
  FramePairer p(kPeriod / 2, 4 * kMs);
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < 12; ++i) {
    const int64_t t = i * kPeriod;
    p.push_left(frame(t, i));
    if (i != 5) p.push_right(frame(t + kMs, i));
    while (auto pr = p.pop()) pairs.emplace_back(tag(pr->left), tag(pr->right));
  }
  // Left 5 waits for a partner until right 6 arrives, which is nearer to left 6.
  ASSERT_EQ(pairs.size(), 11u);
  for (const auto& [l, r] : pairs) EXPECT_EQ(l, r);
  EXPECT_EQ(p.stats().dropped_left, 1u);
  EXPECT_EQ(p.stats().dropped_right, 0u);
}

// Skew beyond the warning threshold still pairs but is counted; beyond the limit never pairs.
TEST(FramePairer, WarnsOnSkewAndRefusesBeyondLimit) {
  FramePairer p(10 * kMs, 2 * kMs);
  p.push_left(frame(0, 0));
  p.push_right(frame(3 * kMs, 0));  // 3 ms: warned
  auto a = p.pop();
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->skew_ns(), -3 * kMs);
  EXPECT_EQ(p.stats().skew_warnings, 1u);

  p.push_left(frame(100 * kMs, 1));
  p.push_right(frame(115 * kMs, 1));  // 15 ms: too far; left is older and is dropped
  EXPECT_FALSE(p.pop().has_value());
  EXPECT_EQ(p.stats().dropped_left, 1u);
  EXPECT_EQ(p.pending_right(), 1u);
  p.push_left(frame(116 * kMs, 2));
  auto b = p.pop();
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(tag(b->left), 2);
  EXPECT_EQ(p.stats().paired, 2u);
}

// A side that stalls does not grow memory: only max_queue frames wait.
TEST(FramePairer, BoundedQueueWhenOneSideStalls) {
  FramePairer p(kPeriod / 2, 4 * kMs, 3);
  for (int i = 0; i < 20; ++i) p.push_left(frame(i * kPeriod, i));
  EXPECT_EQ(p.pending_left(), 3u);
  EXPECT_EQ(p.stats().dropped_left, 17u);
  p.push_right(frame(19 * kPeriod + kMs, 19));
  auto pr = p.pop();
  ASSERT_TRUE(pr.has_value());
  EXPECT_EQ(tag(pr->left), 19);
}

// A sensor restart (timestamps jump back) flushes that side's stale frames.
TEST(FramePairer, TimestampResetFlushesStaleFrames) {
  FramePairer p(kPeriod / 2, 4 * kMs);
  p.push_left(frame(10 * kPeriod, 1));
  p.push_left(frame(11 * kPeriod, 2));
  p.push_left(frame(kPeriod, 3));
  EXPECT_EQ(p.pending_left(), 1u);
  EXPECT_EQ(p.stats().dropped_left, 2u);
  p.push_right(frame(kPeriod, 3));
  auto pr = p.pop();
  ASSERT_TRUE(pr.has_value());
  EXPECT_EQ(tag(pr->left), 3);
}

TEST(FramePairer, RejectsNonPositiveLimits) {
  EXPECT_THROW(FramePairer(0, 1), std::invalid_argument);
  EXPECT_THROW(FramePairer(1, 1, 0), std::invalid_argument);
}

}  // namespace
