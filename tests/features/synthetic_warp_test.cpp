// A rotated, scaled and blurred copy of a real image with a known homography: SURF keypoints
// reappear where and at the scale predicted, orientations follow the rotation, and the FREAK and
// SURF descriptors of corresponding keypoints match.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "features/evaluation.hpp"
#include "features/freak.hpp"
#include "features/matching.hpp"
#include "features/surf.hpp"
#include "test_data.hpp"

namespace sf = sg::features;

namespace {

constexpr double kRotationDeg = 30.0;  // counter-clockwise on screen (OpenCV's convention)
constexpr double kScale = 0.8;
constexpr double kBlurSigma = 0.5;  // Gaussian blur after the warp (pixels)

struct Warped {
  cv::Mat image1, image2;
  cv::Matx33d H;  // image1 -> image2
};

Warped make_warp() {
  Warped w;
  const cv::Mat full =
      cv::imread(sg::test::data_path("oxford-affine/graf/img1.png").string(), cv::IMREAD_GRAYSCALE);
  w.image1 = full(cv::Rect(80, 80, 640, 480)).clone();
  const cv::Mat R = cv::getRotationMatrix2D({320.f, 240.f}, kRotationDeg, kScale);
  cv::warpAffine(w.image1, w.image2, R, w.image1.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  cv::GaussianBlur(w.image2, w.image2, cv::Size(0, 0), kBlurSigma);
  w.H = cv::Matx33d::eye();
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) w.H(r, c) = R.at<double>(r, c);
  return w;
}

// Image-1 keypoint index -> the image-2 keypoint nearest its prediction (within 2 px and 25 % in
// scale), or -1.
std::vector<int> correspondences(const std::vector<cv::KeyPoint>& k1,
                                 const std::vector<cv::KeyPoint>& k2, const cv::Matx33d& H) {
  std::vector<int> c(k1.size(), -1);
  for (size_t i = 0; i < k1.size(); ++i) {
    const cv::Point2f q = sf::apply_homography(H, k1[i].pt);
    double best = 2.0;
    for (size_t j = 0; j < k2.size(); ++j) {
      const double d = cv::norm(k2[j].pt - q);
      if (d < best && std::abs(std::log(k2[j].size / (k1[i].size * kScale))) < std::log(1.25)) {
        best = d;
        c[i] = static_cast<int>(j);
      }
    }
  }
  return c;
}

// Orientation errors of the corresponding pairs, the strongest image-1 keypoints first.
std::vector<double> strongest_errors(const std::vector<cv::KeyPoint>& k1,
                                     const std::vector<cv::KeyPoint>& k2,
                                     const std::vector<int>& corr, size_t n);

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Angle difference (degrees) after removing the known rotation. The image rotates by -30
// degrees in OpenCV's clockwise keypoint convention.
double angle_error(float a1, float a2) {
  return std::abs(std::remainder(a2 - a1 + kRotationDeg, 360.0));
}

std::vector<double> strongest_errors(const std::vector<cv::KeyPoint>& k1,
                                     const std::vector<cv::KeyPoint>& k2,
                                     const std::vector<int>& corr, size_t n) {
  std::vector<size_t> idx;
  for (size_t i = 0; i < k1.size(); ++i)
    if (corr[i] >= 0) idx.push_back(i);
  std::sort(idx.begin(), idx.end(),
            [&](size_t a, size_t b) { return k1[a].response > k1[b].response; });
  if (idx.size() > n) idx.resize(n);
  std::vector<double> e;
  for (size_t i : idx) e.push_back(angle_error(k1[i].angle, k2[corr[i]].angle));
  return e;
}

class SyntheticWarp : public ::testing::Test {
 protected:
  void SetUp() override {
    SG_REQUIRE_DATA("oxford-affine/graf/img1.png");
    w_ = make_warp();
    d1_.detect(w_.image1, k1_);
    d2_.detect(w_.image2, k2_);
    corr_ = correspondences(k1_, k2_, w_.H);
  }
  int found() const {
    return static_cast<int>(
        std::count_if(corr_.begin(), corr_.end(), [](int c) { return c >= 0; }));
  }

  Warped w_;
  sf::SurfDetector d1_, d2_;
  std::vector<cv::KeyPoint> k1_, k2_;
  std::vector<int> corr_;
};

}  // namespace

TEST_F(SyntheticWarp, KeypointsReappearAtPredictedPositionAndScale) {
  ASSERT_GT(k1_.size(), 500u);
  ASSERT_GT(k2_.size(), 500u);
  // Of the image-1 keypoints that stay inside image 2, how many reappear (2 px, 25 % in scale).
  int inside = 0;
  std::vector<double> pos_err, scale_err;
  for (size_t i = 0; i < k1_.size(); ++i) {
    const cv::Point2f q = sf::apply_homography(w_.H, k1_[i].pt);
    if (q.x < 20 || q.y < 20 || q.x > w_.image2.cols - 20 || q.y > w_.image2.rows - 20) continue;
    ++inside;
    if (corr_[i] < 0) continue;
    pos_err.push_back(cv::norm(k2_[corr_[i]].pt - q));
    scale_err.push_back(std::abs(k2_[corr_[i]].size / (k1_[i].size * kScale) - 1.0));
  }
  const double reappear = static_cast<double>(pos_err.size()) / inside;
  // Measured 0.40: the blur and the 0.8 zoom remove many of the finest-scale blobs.
  EXPECT_GT(reappear, 0.35);
  // Position error in image-2 pixels: ~0.45 px for octave 0 under pure rotation, ~0.9 px with the
  // 0.8 zoom and the coarser sampling of octaves 1-2 (measured 0.87 overall).
  EXPECT_LT(median(pos_err), 1.1);
  EXPECT_LT(median(scale_err), 0.13);  // measured 0.098
}

TEST_F(SyntheticWarp, SurfOrientationFollowsTheRotation) {
  sf::assign_surf_orientations(d1_.integral(), k1_);
  sf::assign_surf_orientations(d2_.integral(), k2_);
  std::vector<double> err;
  for (size_t i = 0; i < k1_.size(); ++i)
    if (corr_[i] >= 0) err.push_back(angle_error(k1_[i].angle, k2_[corr_[i]].angle));
  ASSERT_GT(err.size(), 300u);
  std::printf("SURF orientation error: median %.2f deg over %zu, %.2f over the 200 strongest\n",
              median(err), err.size(), median(strongest_errors(k1_, k2_, corr_, 200)));
  EXPECT_LT(median(err), 5.0);  // measured 4.8 (round blobs have no clear direction)
}

TEST_F(SyntheticWarp, FreakOrientationFollowsTheRotationAndDescriptorsMatch) {
  cv::Mat f1, f2;
  sf::describe_freak(d1_.integral(), k1_, {}, f1);
  sf::describe_freak(d2_.integral(), k2_, {}, f2);
  ASSERT_EQ(f1.rows, static_cast<int>(k1_.size()));
  ASSERT_EQ(f1.cols, sf::kFreakBytes);
  std::vector<double> err;
  for (size_t i = 0; i < k1_.size(); ++i)
    if (corr_[i] >= 0) err.push_back(angle_error(k1_[i].angle, k2_[corr_[i]].angle));
  std::printf("FREAK orientation error: median %.2f deg over %zu, %.2f over the 200 strongest\n",
              median(err), err.size(), median(strongest_errors(k1_, k2_, corr_, 200)));
  EXPECT_LT(median(err), 5.0);  // measured 3.9
  // Corresponding keypoints: the partner is the nearest descriptor for most of them.
  std::vector<sf::Knn2> nn;
  sf::hamming_knn2(f1, f2, nn);
  int hits = 0, n = 0;
  std::vector<double> d_corr, d_other;
  for (size_t i = 0; i < k1_.size(); ++i) {
    if (corr_[i] < 0) continue;
    ++n;
    hits += nn[i][0].trainIdx == corr_[i];
    d_corr.push_back(sf::hamming_distance(f1.ptr(i), f2.ptr(corr_[i]), sf::kFreakBytes));
    d_other.push_back(
        sf::hamming_distance(f1.ptr(i), f2.ptr((corr_[i] + 101) % f2.rows), sf::kFreakBytes));
  }
  EXPECT_GT(static_cast<double>(hits) / n, 0.6);  // measured 0.69
  EXPECT_LT(median(d_corr), 0.5 * median(d_other));
}

TEST_F(SyntheticWarp, SurfDescriptorsOfCorrespondingKeypointsMatch) {
  sf::assign_surf_orientations(d1_.integral(), k1_);
  sf::assign_surf_orientations(d2_.integral(), k2_);
  for (bool extended : {false, true}) {
    cv::Mat f1, f2;
    sf::describe_surf(d1_.integral(), k1_, extended, f1);
    sf::describe_surf(d2_.integral(), k2_, extended, f2);
    ASSERT_EQ(f1.cols, extended ? 128 : 64);
    ASSERT_EQ(f1.type(), CV_32F);
    EXPECT_NEAR(cv::norm(f1.row(0)), 1.0, 1e-4);
    std::vector<sf::Knn2> nn;
    sf::knn2(f1, f2, cv::NORM_L2, {}, nn);
    int hits = 0, n = 0;
    for (size_t i = 0; i < k1_.size(); ++i) {
      if (corr_[i] < 0) continue;
      ++n;
      hits += nn[i][0].trainIdx == corr_[i];
    }
    // Measured 0.62 (64-D) and 0.58 (128-D): the rest are mostly the ambiguous round blobs.
    EXPECT_GT(static_cast<double>(hits) / n, 0.5) << "extended " << extended;
  }
}

TEST_F(SyntheticWarp, UprightSurfIsNotRotationInvariantButMatchesUnrotated) {
  // Same image, no rotation: U-SURF descriptors (angle -1) are identical.
  std::vector<cv::KeyPoint> up = k1_;
  for (auto& k : up) k.angle = -1.f;
  cv::Mat a, b;
  sf::describe_surf(d1_.integral(), up, false, a);
  sf::describe_surf(d1_.integral(), up, false, b);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  // Under the 30 degree turn, upright descriptors match worse than oriented ones.
  std::vector<cv::KeyPoint> up2 = k2_;
  for (auto& k : up2) k.angle = -1.f;
  cv::Mat c;
  sf::describe_surf(d2_.integral(), up2, false, c);
  std::vector<sf::Knn2> nn;
  sf::knn2(a, c, cv::NORM_L2, {}, nn);
  int hits = 0, n = 0;
  for (size_t i = 0; i < k1_.size(); ++i)
    if (corr_[i] >= 0) {
      ++n;
      hits += nn[i][0].trainIdx == corr_[i];
    }
  EXPECT_LT(static_cast<double>(hits) / n, 0.5);
}
