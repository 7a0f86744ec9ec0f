// Rendered chessboard views of a known rig: calibration recovers focal lengths, principal points
// and baseline within 0.5 %; a mismatched pair is flagged and dropped.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include <opencv2/calib3d.hpp>

#include <cmath>

#include "calib/calibrate_stereo.hpp"
#include "calib/calibration_parameters.hpp"
#include "sim/chessboard_views.hpp"
#include "sim/default_rig.hpp"

namespace sg::calib {
namespace {

struct Views {
  std::vector<cv::Mat> left, right;
};

const Views& views() {
  static const Views v = [] {
    const sim::StereoRenderer r(sim::default_rig(), std::make_shared<const sim::TextureSet>());
    Views out;
    for (const auto& bv : sim::generate_board_views(r, sim::BoardSpec{}, 12, 21)) {
      out.left.push_back(bv.left);
      out.right.push_back(bv.right);
    }
    return out;
  }();
  return v;
}

void expect_close(double got, double truth, const char* what) {
  EXPECT_LT(std::abs(got - truth) / std::abs(truth), 0.005)
      << what << ": " << got << " vs true " << truth;
}

CalibrateOptions options() {
  CalibrateOptions o;
  o.board = Board{BoardKind::chessboard, 9, 6, 0.025, 0.0, ""};
  return o;
}

}  // namespace

TEST(GeneratedCalib, RecoversIntrinsicsAndBaselineWithinHalfAPercent) {
  const StereoCalibration truth = sim::default_rig();
  const auto& v = views();
  const CalibrationReport r = calibrate_stereo(v.left, v.right, {}, {}, options());
  const StereoCalibration& c = r.calib;
  std::printf(
      "fx %.3f/%.3f fy %.3f/%.3f cx %.3f/%.3f cy %.3f/%.3f baseline %.5f/%.5f, stereo RMS %.3f\n",
      c.K1.at<double>(0, 0), truth.K1.at<double>(0, 0), c.K1.at<double>(1, 1),
      truth.K1.at<double>(1, 1), c.K1.at<double>(0, 2), truth.K1.at<double>(0, 2),
      c.K1.at<double>(1, 2), truth.K1.at<double>(1, 2), cv::norm(c.T), cv::norm(truth.T),
      c.rms_stereo);
  EXPECT_EQ(r.views_used, 12);
  for (int cam = 0; cam < 2; ++cam) {
    const cv::Mat& K = cam ? c.K2 : c.K1;
    const cv::Mat& Kt = cam ? truth.K2 : truth.K1;
    expect_close(K.at<double>(0, 0), Kt.at<double>(0, 0), "fx");
    expect_close(K.at<double>(1, 1), Kt.at<double>(1, 1), "fy");
    expect_close(K.at<double>(0, 2), Kt.at<double>(0, 2), "cx");
    expect_close(K.at<double>(1, 2), Kt.at<double>(1, 2), "cy");
  }
  expect_close(cv::norm(c.T), cv::norm(truth.T), "baseline");
  EXPECT_LT(c.rms_stereo, 0.3);
}

TEST(GeneratedCalib, FlagsAndDropsAMismatchedPair) {
  const auto& v = views();
  std::vector<cv::Mat> right = v.right;
  std::swap(right[3], right[7]);  // two pairs whose images come from different board poses
  CalibrateOptions o = options();
  o.drop_outliers = true;
  const CalibrationReport r = calibrate_stereo(v.left, right, {}, {}, o);
  EXPECT_FALSE(r.views[3].used);
  EXPECT_FALSE(r.views[7].used);
  EXPECT_EQ(r.views_used, 10);
  EXPECT_EQ(r.views_rejected, 2);
  EXPECT_LT(r.calib.rms_stereo, 0.3);
  expect_close(cv::norm(r.calib.T), cv::norm(sim::default_rig().T), "baseline");
}

// The parameter covariance: symmetric, the free parameters' sigmas small but not zero, the true
// values within 4 sigma of the estimate; k3 fixed by the camera flags has none.
TEST(GeneratedCalib, CarriesTheParametersCovariance) {
  const StereoCalibration truth = sim::default_rig();
  const auto& v = views();
  CalibrateOptions o = options();
  o.camera_flags = cv::CALIB_FIX_K3;
  const StereoCalibration c = calibrate_stereo(v.left, v.right, {}, {}, o).calib;
  const int n = parameter_count(c);
  ASSERT_EQ(n, 24);
  ASSERT_EQ(c.parameter_covariance.rows, n);
  ASSERT_EQ(c.parameter_covariance.cols, n);
  EXPECT_LT(cv::norm(c.parameter_covariance - c.parameter_covariance.t()),
            1e-9 * cv::norm(c.parameter_covariance));
  const std::vector<std::string> names = parameter_names(c);
  const cv::Mat pe = calibration_parameters(c), pt = calibration_parameters(truth);
  for (int i = 0; i < n; ++i) {
    const std::string& k = names[static_cast<size_t>(i)];
    const double sigma = std::sqrt(c.parameter_covariance.at<double>(i, i));
    if (k == "D1[4]" || k == "D2[4]") {
      EXPECT_EQ(sigma, 0.0) << k;
      continue;
    }
    EXPECT_GT(sigma, 0.0) << k;
    if (k[0] == 'f' || k[0] == 'c') {
      EXPECT_LT(sigma, 2.0) << k << " (px)";
    }
    EXPECT_LT(std::abs(pe.at<double>(i) - pt.at<double>(i)), 4 * sigma) << k;
  }
}

TEST(GeneratedCalib, RejectsBadInputWithClearErrors) {
  // Counts and sizes are checked before any detection, so plain images do.
  const std::vector<cv::Mat> left(12, cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)));
  const std::vector<cv::Mat> fewer(11, cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)));
  try {
    calibrate_stereo(left, fewer, {}, {}, options());
    FAIL() << "unequal counts accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("12 left images but 11 right images"), std::string::npos)
        << e.what();
  }
  std::vector<cv::Mat> small = left;
  small[2] = cv::Mat(240, 320, CV_8UC1, cv::Scalar(0));
  try {
    calibrate_stereo(left, small, {}, {"r1", "r2", "r3"}, options());
    FAIL() << "different sizes accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("r3 is 320x240"), std::string::npos) << e.what();
  }
  try {
    calibrate_stereo(left, left, {}, {}, options());
    FAIL() << "blank images accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not found in any of 12 views"), std::string::npos)
        << e.what();
  }
}

}  // namespace sg::calib
