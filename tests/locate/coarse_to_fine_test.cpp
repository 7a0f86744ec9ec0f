// Scale-aware locate: the model's simulated views reach the steep tilts a tilted table shows, and
// a second, finer pass searches the image again when the first one found nothing (small or far
// faces). Scenes from the accuracy benchmark's varied pool, tuning seeds where the first pass
// alone misses the part; the true rig, so only the pass makes the difference.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "locate/locator.hpp"
#include "scene_pool.hpp"
#include "seed_sets.hpp"
#include "sim/default_rig.hpp"
#include "sim/locate_score.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"
#include "sim/workpiece_photo.hpp"
#include "sim/workpiece_reference.hpp"

namespace {

TEST(ModelViews, MoreDirectionsAtSteepTilts) {
  EXPECT_EQ(sg::locate::directions_at_tilt(4, 0), 4);
  EXPECT_EQ(sg::locate::directions_at_tilt(4, 35), 4);
  EXPECT_EQ(sg::locate::directions_at_tilt(4, 55), 4);
  EXPECT_EQ(sg::locate::directions_at_tilt(4, 65), 5);
  EXPECT_EQ(sg::locate::directions_at_tilt(4, 68), 6);
  EXPECT_EQ(sg::locate::directions_at_tilt(4, 72), 7);
  for (double t = 0; t < 85; t += 1)
    EXPECT_LE(sg::locate::directions_at_tilt(4, t), sg::locate::directions_at_tilt(4, t + 1));
}

TEST(ModelViews, SteepTiltAddsKeypoints) {
  const auto tex = std::make_shared<const sg::sim::TextureSet>();
  sg::sim::WorkpieceSpec part;
  sg::locate::ModelSpec spec = sg::sim::sim_model_spec(part);
  spec.tilts_deg = {35, 55};
  const auto two = sg::sim::build_sim_model(tex, part, spec);
  spec.tilts_deg = {35, 55, 68};
  const auto three = sg::sim::build_sim_model(tex, part, spec);
  // Six more warped views: clearly more keypoints, on the same face.
  EXPECT_GT(three.size(), two.size() * 5 / 4);
}

// Faces seen steeply or far and blurred: the default model views (35/55/70 deg, each view also
// at 0.6 and 0.36) find parts that views at 35/55 deg at one scale miss, within the bounds.
// Photo models, the true rig, the keypoints' stage alone; tuning scenes (on 7200-7295 the
// default views found 33 parts and 35/55 x 1 30: 5 only the default found, 7205, 7244 and 7279
// among them, all faces seen at 67-69 deg, and 2 only 35/55 x 1; 7222 is one both find), so
// this shows the mechanism, not a held-out rate.
TEST(ModelViews, SteepAndSmallerViewsFindMoreParts) {
  const auto tex = std::make_shared<const sg::sim::TextureSet>();
  const auto rig = sg::sim::default_rig();
  const sg::sim::StereoRenderer renderer(rig, tex);
  int found_default = 0, found_before = 0, tried = 0;
  for (const uint64_t seed : {7205ull, 7222ull, 7244ull, 7279ull}) {
    sg::tools::seed_set("tuning", seed, 1);
    const sg::tools::PoolScene ps =
        sg::tools::draw_scene(sg::tools::Pool::varied, seed, false, 0.4, 1.2, tex->names());
    const sg::sim::SimScene scene = sg::sim::generate_scene(rig, *tex, ps.options, seed);
    const auto pair = renderer.render(scene, 0, 2);
    sg::locate::ModelSpec before = sg::sim::sim_model_spec(ps.part);
    before.tilts_deg = {35, 55};
    before.scales = {1};
    const sg::locate::ModelSpec now = sg::sim::sim_model_spec(ps.part);
    ASSERT_GT(now.tilts_deg.size(), before.tilts_deg.size());
    int found[2] = {0, 0}, sc_parts = 0;
    for (int k = 0; k < 2; ++k) {
      const auto model = sg::sim::build_photo_model(tex, ps.part, scene, k ? now : before, seed);
      // The keypoints' stage is what the views change: the outline and plane-view stages after
      // it are off, and so is the joint refinement of the pose, which takes parts over the sigma
      // limit either way.
      sg::locate::LocateOptions lo;
      lo.outline.enabled = false;
      lo.plane_view.enabled = false;
      lo.joint_refine = 0;
      sg::locate::Locator loc(model, rig, cv::Affine3d::Identity(), lo);
      const auto r = loc.locate(pair.left, pair.right);
      const auto sc = sg::sim::score_scene(r, scene);
      EXPECT_EQ(sc.false_detections, 0) << seed << (k ? " default views" : " 35/55 x 1");
      for (const auto& e : sc.errors) {
        EXPECT_LT(e.position_m, 0.004) << seed;
        EXPECT_LT(e.rotation_rad * 180 / CV_PI, 2.0) << seed;
      }
      found[k] = sc.detected;
      sc_parts = sc.workpieces;
    }
    std::printf("seed %llu (%s, %s): 35/55 x 1 found %d, default views %d of %d\n",
                static_cast<unsigned long long>(seed), ps.group.c_str(), ps.part.texture.c_str(),
                found[0], found[1], sc_parts);
    found_before += found[0];
    found_default += found[1];
    ++tried;
  }
  std::printf("found: 35/55 x 1 %d, default views %d, over %d scenes\n", found_before,
              found_default, tried);
  EXPECT_GE(found_default, found_before + 2);
}

TEST(CoarseToFine, SecondPassFindsSmallFarParts) {
  const auto tex = std::make_shared<const sg::sim::TextureSet>();
  const auto rig = sg::sim::default_rig();
  const sg::sim::StereoRenderer renderer(rig, tex);
  int only_second = 0, tried = 0;
  for (const uint64_t seed :
       {7200ull, 7207ull, 7210ull, 7221ull, 7227ull, 7230ull, 7241ull, 7243ull}) {
    sg::tools::seed_set("tuning", seed, 1);
    const sg::tools::PoolScene ps =
        sg::tools::draw_scene(sg::tools::Pool::varied, seed, false, 0.4, 1.2, tex->names());
    ASSERT_EQ(ps.group, "far_small") << seed;
    const sg::sim::SimScene scene = sg::sim::generate_scene(rig, *tex, ps.options, seed);
    const auto model = sg::sim::build_sim_model(tex, ps.part, sg::sim::sim_model_spec(ps.part));
    const auto pair = renderer.render(scene, 0, 2);
    sg::locate::LocateOptions one;
    one.retry_upsample = 0;
    one.plane_view.enabled = false;  // the passes are compared, not what comes after them
    sg::locate::Locator first(model, rig, cv::Affine3d::Identity(), one);
    const auto r1 = first.locate(pair.left, pair.right);
    if (r1.found) continue;  // the first pass found it here: nothing to show
    std::printf("seed %llu: first pass missed it\n", static_cast<unsigned long long>(seed));
    ++tried;
    sg::locate::LocateOptions two;
    ASSERT_GT(two.retry_upsample, two.upsample);  // on by default
    two.plane_view.enabled = false;
    sg::locate::Locator both(model, rig, cv::Affine3d::Identity(), two);
    const auto r2 = both.locate(pair.left, pair.right);
    EXPECT_GT(r2.features, r1.features) << seed;  // the second pass's keypoints are added
    if (!r2.found) continue;
    const auto sc = sg::sim::score_scene(r2, scene);
    EXPECT_EQ(sc.false_detections, 0) << seed;
    ASSERT_EQ(sc.detected, 1) << seed;
    EXPECT_LT(sc.errors[0].position_m, 0.004) << seed;
    EXPECT_DOUBLE_EQ(r2.instances[0].upsample, two.retry_upsample) << seed;
    std::printf("seed %llu: found by the finer pass\n", static_cast<unsigned long long>(seed));
    ++only_second;
  }
  std::printf("found only by the finer pass: %d of %d missed by the first\n", only_second, tried);
  EXPECT_GE(tried, 3);
  EXPECT_GE(only_second, 2);
}

}  // namespace
