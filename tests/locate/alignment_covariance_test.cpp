// The dense alignment's own covariance (FaceAlignment::covariance) against the spread of its
// errors: a photographic face warped into an image by a known homography, fresh pixel noise in
// every trial, aligned by align_face from a start a pixel or two off; the errors of the aligned
// face's corners and centre over the trials match the sigma the covariance gives them.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "locate/locate_stages.hpp"
#include "sim/textures.hpp"

namespace {

cv::Point2d apply(const cv::Matx33d& H, const cv::Point2d& q) {
  const cv::Vec3d h = H * cv::Vec3d(q.x, q.y, 1);
  return {h[0] / h[2], h[1] / h[2]};
}

// Jacobian (2 x 8) of H q with respect to H's first 8 entries (H(2,2) = 1).
Eigen::Matrix<double, 2, 8> jacobian(const cv::Matx33d& H, const cv::Point2d& q) {
  const double w = H(2, 0) * q.x + H(2, 1) * q.y + 1.0;
  const cv::Point2d p = apply(H, q);
  Eigen::Matrix<double, 2, 8> g;
  g << q.x / w, q.y / w, 1 / w, 0, 0, 0, -p.x * q.x / w, -p.x * q.y / w, 0, 0, 0, q.x / w, q.y / w,
      1 / w, -p.y * q.x / w, -p.y * q.y / w;
  return g;
}

struct Spread {
  double ratio = 0;  // RMS over trials and points of error / sigma
  int trials = 0;
};

// `noise` grey levels of white noise on a face of `texture` seen through a perspective H.
Spread alignment_spread(const std::string& texture, double noise, int trials) {
  const cv::Mat photo =
      cv::imread(sg::sim::default_texture_dir() + "/" + texture + ".jpg", cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(photo.empty()) << texture;
  if (photo.empty()) return {};
  sg::locate::WorkpieceModel model;
  model.face_width = 0.10;
  model.face_height = 0.08;
  cv::resize(photo, model.face_image, {200, 160}, 0, 0, cv::INTER_AREA);
  // Face mm -> image: the corners on a tilted quadrilateral about 240 px across.
  const std::vector<cv::Point2f> face{{-50, 40}, {50, 40}, {50, -40}, {-50, -40}};
  const std::vector<cv::Point2f> image{{205, 128}, {452, 141}, {437, 338}, {214, 352}};
  cv::Matx33d H;
  cv::getPerspectiveTransform(face, image).convertTo(cv::Mat(3, 3, CV_64F, H.val), CV_64F);
  H *= 1.0 / H(2, 2);
  // Face image pixel -> face mm (pixel centres), then through H; a grey background around it.
  const double fw = model.face_image.cols, fh = model.face_image.rows;
  const cv::Matx33d F(100.0 / fw, 0, -50 + 50.0 / fw, 0, -80.0 / fh, 40 - 40.0 / fh, 0, 0, 1);
  cv::Mat clean(480, 640, CV_32F, cv::Scalar(128));
  cv::Mat face_f;
  model.face_image.convertTo(face_f, CV_32F);
  cv::warpPerspective(face_f, clean, cv::Mat(H * F), clean.size(), cv::INTER_CUBIC,
                      cv::BORDER_TRANSPARENT);
  std::mt19937 rng(7);
  std::normal_distribution<double> shift(0.0, 1.0);
  const std::vector<cv::Point2d> points{{-40, 32}, {40, 32}, {40, -32}, {-40, -32}, {0, 0}};
  double sq = 0;
  int n = 0;
  Spread out;
  for (int k = 0; k < trials; ++k) {
    cv::Mat noisy(clean.size(), CV_32F), grey;
    cv::randn(noisy, 0, noise);
    noisy += clean;
    noisy.convertTo(grey, CV_8U);
    std::vector<cv::Point2f> start;
    for (const cv::Point2f& p : image)
      start.emplace_back(p.x + static_cast<float>(shift(rng)),
                         p.y + static_cast<float>(shift(rng)));
    cv::Matx33d H0;
    cv::getPerspectiveTransform(face, start).convertTo(cv::Mat(3, 3, CV_64F, H0.val), CV_64F);
    sg::locate::AlignOptions o;
    o.epsilon = 1e-7;  // converged: the test is about the noise, not where ECC stops
    o.max_iterations = 40;
    o.min_correlation = 0.2;  // the noisier trials of a low-contrast texture are aligned too
    const sg::locate::FaceAlignment al = sg::locate::align_face(model, grey, H0, o);
    EXPECT_TRUE(al.ok && al.has_covariance) << texture << " trial " << k;
    if (!al.ok || !al.has_covariance) continue;
    Eigen::Matrix<double, 8, 8> C;
    for (int i = 0; i < 8; ++i)
      for (int j = 0; j < 8; ++j) C(i, j) = al.covariance(i, j);
    for (const cv::Point2d& q : points) {
      const cv::Point2d e = apply(al.H, q) - apply(H, q);
      const Eigen::Matrix<double, 2, 8> g = jacobian(H, q);
      const Eigen::Matrix2d P = g * C * g.transpose();
      sq += e.x * e.x / P(0, 0) + e.y * e.y / P(1, 1);
      n += 2;
    }
    ++out.trials;
  }
  out.ratio = std::sqrt(sq / std::max(1, n));
  return out;
}

TEST(AlignmentCovariance, MatchesTheSpreadOfTheAlignmentOverNoiseTrials) {
  // A photograph and a low-contrast wood grain (correlation about 0.95 / 0.7 at the higher noise).
  const std::vector<std::pair<std::string, double>> cases{
      {"baboon", 10}, {"baboon", 25}, {"wood", 8}, {"wood", 16}};
  for (const auto& [texture, noise] : cases) {
    const Spread s = alignment_spread(texture, noise, 60);
    std::printf("%s, noise %.0f: RMS error / sigma %.3f (%d trials)\n", texture.c_str(), noise,
                s.ratio, s.trials);
    EXPECT_EQ(s.trials, 60);
    // 60 trials x 10 coordinates, correlated between the points: a few tenths of scatter.
    EXPECT_GT(s.ratio, 0.75) << texture << " noise " << noise;
    EXPECT_LT(s.ratio, 1.33) << texture << " noise " << noise;
  }
}

}  // namespace
