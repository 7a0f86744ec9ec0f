// Real images: Oxford graf (viewpoint) and boat (zoom + rotation), img1 -> img2 and img1 -> img3.
// SURF repeatability and SURF_FREAK's correct-match ratio after MSAC, against fixed thresholds and
// against OpenCV's SIFT run here on the same images.
//
// Thresholds (measured with the defaults: hessian 40, FREAK pattern scale 10, ratio 0.8 +
// cross-check, MSAC 3 px; repeatability by the 2.5 px + 1.5x size criterion):
//   pair          our rep.  SIFT rep.  our correct ratio  SIFT ratio  our correct matches
//   graf 1->2     0.479     0.529      0.968              0.981       689
//   graf 1->3     0.390     0.409      0.996              0.959       262
//   boat 1->2     0.476     0.522      0.999              0.999       956
//   boat 1->3     0.515     0.582      0.993              1.000       724
// Each threshold sits about 0.05 below the measured repeatability and at 0.94 for the ratio, so a
// regression in localisation or in the descriptor trips it while small numeric changes do not.
// Against SIFT: repeatability at most 0.08 below SIFT's (SIFT's DoG localises slightly better
// under this 2.5 px criterion), correct ratio at most 0.03 below.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "features/evaluation.hpp"
#include "features/extractor.hpp"
#include "features/matching.hpp"
#include "features/robust_model.hpp"
#include "test_data.hpp"

namespace sf = sg::features;

namespace {

struct PairResult {
  double repeatability = 0;
  int inliers = 0;
  int correct = 0;
  double correct_ratio = 0;
};

PairResult evaluate(sf::Detector det, sf::Descriptor desc, const cv::Mat& a, const cv::Mat& b,
                    const cv::Matx33d& H) {
  sf::Extractor ex = sf::make_extractor(det, desc);
  std::vector<cv::KeyPoint> k1 = ex.detect(a);
  const std::vector<cv::KeyPoint> det1 = k1;
  const cv::Mat d1 = ex.describe(k1);
  std::vector<cv::KeyPoint> k2 = ex.detect(b);
  const std::vector<cv::KeyPoint> det2 = k2;
  const cv::Mat d2 = ex.describe(k2);
  PairResult r;
  r.repeatability = sf::repeatability(det1, det2, H, a.size(), b.size()).repeatability;
  const auto m = sf::match_descriptors(d1, d2, ex.norm());
  std::vector<cv::Point2f> p1, p2;
  for (const auto& x : m) {
    p1.push_back(k1[x.queryIdx].pt);
    p2.push_back(k2[x.trainIdx].pt);
  }
  const sf::ModelFit fit = sf::fit_model(p1, p2, sf::Model::homography);
  if (!fit.ok) return r;
  const std::vector<unsigned char> mask(fit.inlier.begin(), fit.inlier.end());
  r.inliers = fit.inliers;
  r.correct = sf::count_correct_matches(k1, k2, m, H, 3.0, &mask);
  r.correct_ratio = static_cast<double>(r.correct) / fit.inliers;
  return r;
}

struct Case {
  const char* seq;
  int to;
  double min_repeatability;
  int min_correct;
};

void run_case(const Case& c) {
  const std::string dir = std::string("oxford-affine/") + c.seq + "/";
  const cv::Mat a =
      cv::imread(sg::test::data_path(dir + "img1.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat b =
      cv::imread(sg::test::data_path(dir + "img" + std::to_string(c.to) + ".png").string(),
                 cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  const cv::Matx33d H =
      sf::read_homography(sg::test::data_path(dir + "H1to" + std::to_string(c.to) + "p").string());
  const PairResult ours = evaluate(sf::Detector::surf, sf::Descriptor::freak, a, b, H);
  const PairResult sift = evaluate(sf::Detector::sift, sf::Descriptor::sift, a, b, H);
  SCOPED_TRACE(std::string(c.seq) + " 1->" + std::to_string(c.to));
  ::testing::Test::RecordProperty("surf_repeatability", std::to_string(ours.repeatability));
  ::testing::Test::RecordProperty("sift_repeatability", std::to_string(sift.repeatability));
  ::testing::Test::RecordProperty("surf_freak_correct_ratio", std::to_string(ours.correct_ratio));
  ::testing::Test::RecordProperty("sift_correct_ratio", std::to_string(sift.correct_ratio));
  EXPECT_GE(ours.repeatability, c.min_repeatability);
  EXPECT_GE(ours.repeatability, sift.repeatability - 0.08);
  EXPECT_GE(ours.correct, c.min_correct);
  EXPECT_GE(ours.correct_ratio, 0.94);
  EXPECT_GE(ours.correct_ratio, sift.correct_ratio - 0.03);
}

}  // namespace

TEST(OxfordGraf, Img1ToImg2) {
  SG_REQUIRE_DATA("oxford-affine/graf");
  run_case({"graf", 2, 0.43, 500});
}
TEST(OxfordGraf, Img1ToImg3) {
  SG_REQUIRE_DATA("oxford-affine/graf");
  run_case({"graf", 3, 0.34, 180});
}
TEST(OxfordBoat, Img1ToImg2) {
  SG_REQUIRE_DATA("oxford-affine/boat");
  run_case({"boat", 2, 0.43, 700});
}
TEST(OxfordBoat, Img1ToImg3) {
  SG_REQUIRE_DATA("oxford-affine/boat");
  run_case({"boat", 3, 0.46, 500});
}
