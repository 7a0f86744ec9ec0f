// Middlebury tsukuba and venus: disparities at the kept SURF_FREAK matches (epipolar filter +
// ZNCC region matching) against the ground truth, and OpenCV's StereoSGBM at the same points.
// The edge check's defaults (shift 5 px = the half window, tolerance 0.75 px) were chosen on
// tsukuba; venus is the held-out pair.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>

#include "features/extractor.hpp"
#include "features/matching.hpp"
#include "stereo/stereo_matcher.hpp"
#include "test_data.hpp"

namespace sg::stereo {
namespace {

struct Case {
  const char* name;
  double scale;  // ground truth value / scale = disparity (px)
  int max_disp;
};

struct Errors {
  int n = 0;
  double median = 0, frac_over_1 = 0;
};

Errors summarise(std::vector<double> e) {
  Errors r;
  r.n = static_cast<int>(e.size());
  if (e.empty()) return r;
  std::sort(e.begin(), e.end());
  r.median = e[e.size() / 2];
  r.frac_over_1 =
      static_cast<double>(std::count_if(e.begin(), e.end(), [](double v) { return v > 1.0; })) /
      e.size();
  return r;
}

class Middlebury : public ::testing::TestWithParam<Case> {};

TEST_P(Middlebury, KeptMatchesHaveAccurateDisparities) {
  const Case c = GetParam();
  SG_REQUIRE_DATA(std::string("middlebury/") + c.name);
  const auto dir = test::data_path(std::string("middlebury/") + c.name);
  const cv::Mat left = cv::imread((dir / "im2.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread((dir / "im6.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat gt = cv::imread((dir / "disp2.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(left.empty());
  ASSERT_FALSE(gt.empty());

  auto ex = features::make_extractor(features::Detector::surf, features::Descriptor::freak);
  const auto fl = ex.extract(left), fr = ex.extract(right);
  const auto dm = features::match_descriptors(fl.descriptors, fr.descriptors, ex.norm());
  std::vector<PointPair> pairs;
  for (const auto& m : dm)
    pairs.push_back({fl.keypoints[size_t(m.queryIdx)].pt, fr.keypoints[size_t(m.trainIdx)].pt});
  StereoMatchOptions opt;
  opt.epipolar.min_disparity = 0;
  opt.epipolar.max_disparity = c.max_disp;
  opt.epipolar.max_row_difference = 1.5;
  const StereoMatchResult res = match_stereo(left, right, pairs, opt);

  auto sgbm = cv::StereoSGBM::create(0, 32, 5, 8 * 25, 32 * 25, 1, 0, 10, 100, 2,
                                     cv::StereoSGBM::MODE_SGBM);
  cv::Mat disp16;
  sgbm->compute(left, right, disp16);

  std::vector<double> ours, peer;
  int sgbm_invalid = 0;
  for (const auto& k : res.kept) {
    const int x = cvRound(k.xl), y = cvRound(k.yl);
    const int g = gt.at<uchar>(y, x);
    if (g == 0) continue;  // unknown
    const double truth = g / c.scale;
    ours.push_back(std::abs(k.disparity - truth));
    const short s = disp16.at<short>(y, x);
    if (s < 0) {
      ++sgbm_invalid;
      peer.push_back(1e9);  // no answer counts as wrong
    } else {
      peer.push_back(std::abs(s / 16.0 - truth));
    }
  }
  const Errors eo = summarise(ours), ep = summarise(peer);
  std::printf("%s: matches %d -> epipolar %d -> region %d -> kept %d; with ground truth %d\n",
              c.name, res.counts.input, res.counts.epipolar, res.counts.region,
              res.counts.left_right, eo.n);
  std::printf("%s: ours   median %.3f px, > 1 px %.1f %%\n", c.name, eo.median,
              100 * eo.frac_over_1);
  std::printf("%s: SGBM   median %.3f px, > 1 px %.1f %% (%d without a disparity)\n", c.name,
              ep.median, 100 * ep.frac_over_1, sgbm_invalid);
  RecordProperty("ours_median_px", std::to_string(eo.median));
  RecordProperty("ours_over_1px_percent", std::to_string(100 * eo.frac_over_1));
  RecordProperty("sgbm_median_px", std::to_string(ep.median));
  RecordProperty("sgbm_over_1px_percent", std::to_string(100 * ep.frac_over_1));
  ASSERT_GE(eo.n, 150);  // the checks reject depth edges, not the bulk of the matches
  EXPECT_LT(eo.median, 0.5);
  // At the same pixels, no more matches off by > 1 px than SGBM's (the shifted-window check
  // rejects the depth-edge matches that made ours twice as many before).
  EXPECT_LE(eo.frac_over_1, ep.frac_over_1);
  EXPECT_LT(eo.frac_over_1, 0.02);
}

INSTANTIATE_TEST_SUITE_P(Sets, Middlebury,
                         ::testing::Values(Case{"tsukuba", 16.0, 16}, Case{"venus", 8.0, 20}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

}  // namespace
}  // namespace sg::stereo
