// MSAC (OpenCV USAC) + least-squares refinement recovers a known homography / affine map from
// noisy matches with outliers.
#include <gtest/gtest.h>

#include "features/evaluation.hpp"
#include "features/robust_model.hpp"

namespace sf = sg::features;

namespace {
void make_points(const cv::Matx33d& H, int n_in, int n_out, std::vector<cv::Point2f>& p1,
                 std::vector<cv::Point2f>& p2) {
  cv::RNG rng(21);
  for (int i = 0; i < n_in + n_out; ++i) {
    const cv::Point2f a(rng.uniform(0.f, 640.f), rng.uniform(0.f, 480.f));
    cv::Point2f b = sf::apply_homography(H, a);
    if (i < n_in)
      b +=
          cv::Point2f(static_cast<float>(rng.gaussian(0.5)), static_cast<float>(rng.gaussian(0.5)));
    else
      b = cv::Point2f(rng.uniform(0.f, 640.f), rng.uniform(0.f, 480.f));
    p1.push_back(a);
    p2.push_back(b);
  }
}
}  // namespace

TEST(RobustModel, HomographyWithFortyPercentOutliers) {
  const cv::Matx33d H(0.9, 0.2, 20, -0.15, 1.05, 10, 2e-4, -1e-4, 1);
  std::vector<cv::Point2f> p1, p2;
  make_points(H, 300, 200, p1, p2);
  const sf::ModelFit fit = sf::fit_model(p1, p2, sf::Model::homography);
  ASSERT_TRUE(fit.ok);
  int true_in = 0;
  for (int i = 0; i < 300; ++i) true_in += fit.inlier[i];
  EXPECT_GE(true_in, 290);
  EXPECT_LE(fit.inliers - true_in, 5);  // random outliers rarely fall within 3 px
  for (const cv::Point2f q : {cv::Point2f(0, 0), cv::Point2f(640, 480), cv::Point2f(320, 100)}) {
    const cv::Point2f e = sf::apply_homography(fit.H, q) - sf::apply_homography(H, q);
    EXPECT_LT(std::hypot(e.x, e.y), 0.5);
  }
}

TEST(RobustModel, AffineModelAndLeastSquares) {
  const cv::Matx33d A(1.1, -0.3, 5, 0.25, 0.95, -7, 0, 0, 1);
  std::vector<cv::Point2f> p1, p2;
  make_points(A, 200, 100, p1, p2);
  const sf::ModelFit fit = sf::fit_model(p1, p2, sf::Model::affine);
  ASSERT_TRUE(fit.ok);
  EXPECT_EQ(fit.H(2, 0), 0.0);
  EXPECT_EQ(fit.H(2, 1), 0.0);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) EXPECT_NEAR(fit.H(r, c), A(r, c), 0.01);
  // Exact points: least squares reproduces the map.
  std::vector<cv::Point2f> a(p1.begin(), p1.begin() + 10), b;
  for (const auto& p : a) b.push_back(sf::apply_homography(A, p));
  cv::Matx33d L;
  ASSERT_TRUE(sf::fit_least_squares(a, b, sf::Model::affine, L));
  EXPECT_LT(cv::norm(L - A, cv::NORM_INF), 1e-4);
}

TEST(RobustModel, TooFewPointsIsNotAModel) {
  std::vector<cv::Point2f> p1 = {{0, 0}, {1, 0}, {0, 1}}, p2 = p1;
  EXPECT_FALSE(sf::fit_model(p1, p2, sf::Model::homography).ok);
  EXPECT_FALSE(sf::fit_model({}, {}, sf::Model::affine).ok);
}
