// The pose's position refined on both images at once (LocateOptions::joint_refine, on by
// default): one rigid pose, the face image warped into the left and the right image, the
// model's scale free. Near parts of the accuracy benchmark's varied pool (tuning seeds from 7800
// on, outside the ranges the joint refinement was tuned on: 7200-7247, 7400-7495), the model from
// a photo of the part, the true rig. Asserted: the refinement loses no part; every part it finds
// is within the scene tests' near bound (2 mm); on the parts found both ways the position RMS is
// below the unrefined poses'; no false pose; with the part taken away, nothing (the rescue of
// mode 2 on too). The RMS of all it finds is printed beside the 0.5 mm target.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "locate/locate_option_table.hpp"
#include "locate/locator.hpp"
#include "pool_case.hpp"
#include "sim/default_rig.hpp"
#include "sim/locate_score.hpp"

namespace {

using Case = sg::test::PoolCase;

sg::locate::LocateResult locate(const Case& c, const sg::locate::LocateOptions& o,
                                const cv::Mat& left, const cv::Mat& right) {
  return sg::locate::Locator(c.model, sg::sim::default_rig(), cv::Affine3d::Identity(), o)
      .locate(left, right);
}

TEST(JointRefine, NearPositionsFromBothImagesAtOnce) {
  ASSERT_EQ(sg::locate::LocateOptions{}.joint_refine, 1);  // on by default
  sg::locate::LocateOptions off;
  off.joint_refine = 0;
  int near = 0, found_on = 0, found_off = 0, both = 0;
  double sq_on = 0, sq_off = 0, sq_all = 0;
  for (uint64_t seed = 7800; seed < 7900 && near < 8; ++seed) {
    Case c;
    if (!sg::test::make_pool_case(seed, c) || c.drawn.group != "near") continue;
    ++near;
    const auto on_r = locate(c, {}, c.pair.left, c.pair.right);
    const auto off_r = locate(c, off, c.pair.left, c.pair.right);
    const auto son = sg::sim::score_scene(on_r, c.scene);
    const auto soff = sg::sim::score_scene(off_r, c.scene);
    EXPECT_EQ(son.false_detections, 0) << seed;
    std::printf("seed %llu %s %.2f m:", static_cast<unsigned long long>(seed),
                c.drawn.part.texture.c_str(), c.drawn.distance);
    if (son.detected == 1) {
      ++found_on;
      const auto& in = on_r.instances[0];
      EXPECT_TRUE(in.joint_refined) << seed;
      const double e = son.errors[0].position_m * 1e3;
      std::printf(" refined %.2f mm %.3f deg (sigma %.2f mm)", e,
                  son.errors[0].rotation_rad * 180 / CV_PI, cv::norm(in.sigma_position) * 1e3);
      EXPECT_LT(e, 2.0) << seed;  // the near group's per-part bound of the scene tests
      sq_all += e * e;
    } else {
      std::printf(" not found refined (%s)", sg::locate::to_string(on_r.reason));
    }
    if (soff.detected == 1) {
      ++found_off;
      EXPECT_FALSE(off_r.instances[0].joint_refined) << seed;
      std::printf(", unrefined %.2f mm %.3f deg", soff.errors[0].position_m * 1e3,
                  soff.errors[0].rotation_rad * 180 / CV_PI);
    }
    std::printf("\n");
    if (son.detected == 1 && soff.detected == 1) {
      ++both;
      sq_on += std::pow(son.errors[0].position_m * 1e3, 2);
      sq_off += std::pow(soff.errors[0].position_m * 1e3, 2);
    }
  }
  ASSERT_GE(near, 6);
  EXPECT_GE(found_on, near - 2);
  EXPECT_GE(found_on, found_off);  // the refinement loses no part
  ASSERT_GE(both, 3);
  const double rms_on = std::sqrt(sq_on / both), rms_off = std::sqrt(sq_off / both);
  const double rms_all = std::sqrt(sq_all / found_on);
  std::printf(
      "%d near parts: %d found refined (position RMS %.2f mm), %d unrefined; on the %d "
      "found both ways %.2f mm refined, %.2f mm not\n",
      near, found_on, rms_all, found_off, both, rms_on, rms_off);
  EXPECT_LT(rms_on, rms_off);
}

TEST(JointRefine, NothingWithoutThePart) {
  // Near scenes with the part taken away (the clutter stays), the rescue of mode 2 on too.
  sg::locate::LocateOptions o;
  o.joint_refine = 2;
  int tried = 0;
  for (uint64_t seed = 7800; seed < 7900 && tried < 4; ++seed) {
    Case c;
    if (!sg::test::make_pool_case(seed, c) || c.drawn.group != "near") continue;
    sg::sim::RenderedPair pair;
    if (!sg::test::render_without_part(seed, c, pair)) continue;
    ++tried;
    EXPECT_TRUE(locate(c, o, pair.left, pair.right).instances.empty()) << seed;
  }
  EXPECT_GE(tried, 3);
}

TEST(JointRefine, OptionsInTheTable) {
  sg::locate::LocateOptions o;
  for (const char* key : {"joint_refine", "joint_max_correlation_loss", "joint_free_rotation",
                          "joint_light_gradient", "joint_sigma_scale"})
    EXPECT_NO_THROW(sg::locate::set_locate_option(o, key, 1)) << key;
  EXPECT_NO_THROW(sg::locate::set_locate_option(o, "joint_max_samples", 4000));
  EXPECT_EQ(o.joint.max_samples, 4000);
  EXPECT_EQ(o.joint_refine, 1);
  EXPECT_TRUE(o.joint_free_rotation);
  EXPECT_THROW(sg::locate::set_locate_option(o, "joint_refine", 3), std::exception);
}

}  // namespace
