// The left face's own pose as the right alignment's seed (LocateOptions::left_face_seed): when
// fewer than min_stereo_points match along the rows (a low-contrast face such as wood or
// cardboard, or one whose texture runs along the rows), the pose the left face's homography
// implies (its known size gives the depth) seeds the right alignment, and the pose comes from both
// aligned faces. Scenes of the accuracy benchmark's varied pool (tuning seeds 7602-7721, outside
// the ranges the locate stages were tuned on), model from a photo of the part, the true rig. The
// path is forced on every candidate by asking for more stereo points than any face gives:
// then, with the seed, the part is found within the near group's bounds (the errors of the
// pose from the stereo points are printed beside, not compared); without it, nothing is; with
// the part taken away, nothing either.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "locate/locator.hpp"
#include "pool_case.hpp"
#include "sim/default_rig.hpp"
#include "sim/locate_score.hpp"

namespace {

using Case = sg::test::PoolCase;

// Near parts of five textures, two of them low-contrast (cardboard, wood).
const std::vector<uint64_t> kSeeds = {7602, 7618, 7620, 7715, 7721};

// Every candidate short of stereo points: only the left face's seed can give a pose.
sg::locate::LocateOptions starved(bool seed) {
  sg::locate::LocateOptions o;
  o.min_stereo_points = 100000;
  o.left_face_seed = seed;
  return o;
}

sg::locate::LocateResult locate(const Case& c, const sg::locate::LocateOptions& o,
                                const sg::sim::RenderedPair& pair) {
  return sg::locate::Locator(c.model, sg::sim::default_rig(), cv::Affine3d::Identity(), o)
      .locate(pair.left, pair.right);
}

TEST(LeftFaceSeed, PoseFromBothFacesWithoutStereoPoints) {
  ASSERT_TRUE(sg::locate::LocateOptions{}.left_face_seed);  // on by default
  int tried = 0, found = 0;
  for (const uint64_t seed : kSeeds) {
    Case c;
    if (!sg::test::make_pool_case(seed, c)) continue;
    ++tried;
    const auto normal = locate(c, {}, c.pair);
    const auto seeded = locate(c, starved(true), c.pair);
    const auto sn = sg::sim::score_scene(normal, c.scene);
    const auto ss = sg::sim::score_scene(seeded, c.scene);
    EXPECT_EQ(ss.false_detections, 0) << seed;
    if (ss.detected != 1) {
      std::printf("seed %llu %s: not found seeded (%s)\n", static_cast<unsigned long long>(seed),
                  c.drawn.part.texture.c_str(), sg::locate::to_string(seeded.reason));
      continue;
    }
    ++found;
    const auto& in = seeded.instances[0];
    EXPECT_EQ(in.pose_source, "both_faces_left_seed") << seed;
    EXPECT_LT(in.stereo_points, 100000) << seed;  // the measured points, not the seed's corners
    const double e = ss.errors[0].position_m * 1e3;
    const double a = ss.errors[0].rotation_rad * 180 / CV_PI;
    std::printf("seed %llu %s: seeded %.2f mm %.3f deg (sigma %.2f mm)",
                static_cast<unsigned long long>(seed), c.drawn.part.texture.c_str(), e, a,
                cv::norm(in.sigma_position) * 1e3);
    if (sn.detected == 1)
      std::printf(", by the stereo points %.2f mm %.3f deg", sn.errors[0].position_m * 1e3,
                  sn.errors[0].rotation_rad * 180 / CV_PI);
    std::printf("\n");
    // The near group's per-part bounds of the scene tests.
    EXPECT_LT(e, 2.0) << seed;
    EXPECT_LT(a, 1.0) << seed;
  }
  EXPECT_GE(tried, 4);
  EXPECT_GE(found, tried - 1);
}

TEST(LeftFaceSeed, WithoutItTooFewStereoPointsIsTheReason) {
  Case c;
  ASSERT_TRUE(sg::test::make_pool_case(kSeeds[0], c));
  const auto r = locate(c, starved(false), c.pair);
  EXPECT_FALSE(r.found);
  EXPECT_EQ(sg::sim::score_scene(r, c.scene).false_detections, 0);
  bool said = false;
  for (const std::string& why : r.rejected)
    said = said || why.find("few_stereo_matches") != std::string::npos;
  EXPECT_TRUE(said) << "no candidate turned down for want of stereo points";
}

// With the part taken away (the clutter stays), every candidate goes through the seeded path
// and none may give a pose.
TEST(LeftFaceSeed, NoPoseWithoutThePart) {
  int tried = 0;
  for (const uint64_t seed : kSeeds) {
    Case c;
    sg::sim::RenderedPair empty;
    if (!sg::test::make_pool_case(seed, c) || !sg::test::render_without_part(seed, c, empty))
      continue;
    ++tried;
    const auto r = locate(c, starved(true), empty);
    EXPECT_FALSE(r.found) << seed;
  }
  EXPECT_GE(tried, 4);
}

}  // namespace
