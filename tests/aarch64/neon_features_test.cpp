// The aarch64 build's feature code takes the SIMD path (OpenCV universal intrinsics = NEON here)
// and gives the same keypoints and descriptors as the native (x86, SSE/AVX) build on one image.
//
// Reference: SG_NEON_REFERENCE, written by the native sg-features-dump (CTest fixture
// aarch64.features_reference_native). Tolerances (stated): same keypoint count and order;
// position within 1e-3 px, size within 1e-3 px, angle within 0.05 deg, response within 1e-4
// relative; SURF descriptor components (unit-length vectors) within 1e-3; FREAK descriptors
// bit-identical for at least 99% of keypoints and within 8 of 512 bits for all (a FREAK bit
// compares two smoothed intensities, so a last-digit difference in the orientation can flip a bit
// that sits on a tie).
#include "features/extractor.hpp"
#include "features/hessian.hpp"
#include "features/integral_image.hpp"
#include "test_data.hpp"

#include <gtest/gtest.h>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdlib>

#if !CV_SIMD128 || !CV_NEON
#error "the aarch64 build must compile OpenCV's universal intrinsics as NEON"
#endif

namespace {

using sg::features::Descriptor;
using sg::features::Detector;

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

TEST(Neon, OpenCvReportsNeonAtRunTime) {
  EXPECT_TRUE(cv::checkHardwareSupport(CV_CPU_NEON));
  EXPECT_NE(cv::getCPUFeaturesLine().find("NEON"), std::string::npos) << cv::getCPUFeaturesLine();
}

// The SIMD Hessian layer (steps 1 and 2 take the intrinsics path) against the scalar reference.
TEST(Neon, SimdHessianLayerMatchesScalarReference) {
  const std::string rel =
      env("SG_NEON_IMAGE").empty() ? "middlebury/tsukuba/im2.png" : env("SG_NEON_IMAGE");
  SG_REQUIRE_DATA(rel);
  const cv::Mat image = cv::imread(sg::test::data_path(rel).string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(image.empty());
  cv::Mat sum;
  sg::features::integral_image(image, sum);
  for (int step : {1, 2}) {
    sg::features::ResponseLayer layer;
    sg::features::hessian_layer(sum, 15, step, layer);
    int checked = 0;
    for (int i = layer.valid.y; i < layer.valid.y + layer.valid.height; i += 7) {
      for (int j = layer.valid.x; j < layer.valid.x + layer.valid.width; j += 5) {
        bool lap = false;
        const float ref = sg::features::hessian_at(sum, 15, j * step, i * step, &lap);
        const float got = layer.det.at<float>(i, j);
        ASSERT_NEAR(got, ref, 1e-4f * std::max(1.f, std::abs(ref)))
            << "step " << step << " sample " << j << "," << i;
        ++checked;
      }
    }
    EXPECT_GT(checked, 500);
  }
}

TEST(Neon, SameFeaturesAsNativeBuild) {
  const std::string rel =
      env("SG_NEON_IMAGE").empty() ? "middlebury/tsukuba/im2.png" : env("SG_NEON_IMAGE");
  SG_REQUIRE_DATA(rel);
  const std::string ref_path = env("SG_NEON_REFERENCE");
  ASSERT_FALSE(ref_path.empty()) << "SG_NEON_REFERENCE not set (run through ctest -L aarch64)";
  cv::FileStorage ref(ref_path, cv::FileStorage::READ);
  ASSERT_TRUE(ref.isOpened()) << "no native reference at " << ref_path;

  const cv::Mat image = cv::imread(sg::test::data_path(rel).string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(image.empty());
  auto freak = sg::features::make_extractor(Detector::surf, Descriptor::freak);
  auto surf = sg::features::make_extractor(Detector::surf, Descriptor::surf);
  const sg::features::Features f = freak.extract(image);
  const sg::features::Features s = surf.extract(image);

  std::vector<cv::KeyPoint> ref_kp, ref_surf_kp;
  cv::Mat ref_freak, ref_surf;
  cv::read(ref["keypoints"], ref_kp);
  cv::read(ref["surf_keypoints"], ref_surf_kp);
  ref["freak"] >> ref_freak;
  ref["surf"] >> ref_surf;

  ASSERT_GT(ref_kp.size(), 100u);
  ASSERT_EQ(f.keypoints.size(), ref_kp.size());
  for (std::size_t i = 0; i < ref_kp.size(); ++i) {
    const cv::KeyPoint& a = f.keypoints[i];
    const cv::KeyPoint& b = ref_kp[i];
    ASSERT_NEAR(a.pt.x, b.pt.x, 1e-3f) << "keypoint " << i;
    ASSERT_NEAR(a.pt.y, b.pt.y, 1e-3f) << "keypoint " << i;
    ASSERT_NEAR(a.size, b.size, 1e-3f) << "keypoint " << i;
    ASSERT_NEAR(a.response, b.response, 1e-4f * std::abs(b.response)) << "keypoint " << i;
    float da = std::abs(a.angle - b.angle);
    da = std::min(da, 360.f - da);
    ASSERT_LT(da, 0.05f) << "keypoint " << i;
    ASSERT_EQ(a.class_id, b.class_id) << "keypoint " << i;
  }

  ASSERT_EQ(f.descriptors.size(), ref_freak.size());
  ASSERT_EQ(f.descriptors.type(), ref_freak.type());
  int identical = 0, worst = 0;
  for (int i = 0; i < ref_freak.rows; ++i) {
    const int d =
        static_cast<int>(cv::norm(f.descriptors.row(i), ref_freak.row(i), cv::NORM_HAMMING));
    identical += d == 0;
    worst = std::max(worst, d);
  }
  EXPECT_GE(identical, static_cast<int>(std::ceil(0.99 * ref_freak.rows)))
      << "worst " << worst << " bits";
  EXPECT_LE(worst, 8);
  RecordProperty("freak_identical", identical);
  RecordProperty("freak_worst_bits", worst);

  ASSERT_EQ(s.keypoints.size(), ref_surf_kp.size());
  ASSERT_EQ(s.descriptors.size(), ref_surf.size());
  EXPECT_LT(cv::norm(s.descriptors, ref_surf, cv::NORM_INF), 1e-3);
  std::printf(
      "[ NEON     ] %zu keypoints; FREAK identical %d/%d (worst %d bits); SURF max |diff| %.3g\n",
      f.keypoints.size(), identical, ref_freak.rows, worst,
      cv::norm(s.descriptors, ref_surf, cv::NORM_INF));
}

}  // namespace
