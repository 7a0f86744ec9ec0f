// Locate on scenes it was not tuned on: a handful drawn from the accuracy benchmark's varied pool
// (tools/locate-accuracy/scene_pool.hpp: texture, face size, distance, tilt, noise, blur,
// occlusion, shadows, highlight) with seeds of the held-out `report` set, and look-alike scenes (a
// second box with the same face); the model from a photo of the part (sim/workpiece_photo.hpp).
// Checked: never a false or wrong pose; the detections within the far/small group's bounds. The
// detection rate on this pool is below the targets (BENCHMARKS.md, "Cell: locate"): the
// floor asserted here is what locate reaches today, not the target.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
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

struct SceneTally {
  int parts = 0, detected = 0, scenes = 0;
};

// Locates every scene of `seeds` and checks each detection: no false one, none off by more
// than 4 mm or 2 deg (the far/small group's RMS bounds are 1.5 mm and 1 deg).
SceneTally locate_scenes(const std::vector<uint64_t>& seeds, bool lookalike) {
  const auto tex = std::make_shared<const sg::sim::TextureSet>();
  const auto rig = sg::sim::default_rig();
  const sg::sim::StereoRenderer renderer(rig, tex);
  SceneTally run;
  for (const uint64_t seed : seeds) {
    const sg::tools::PoolScene ps =
        sg::tools::draw_scene(sg::tools::Pool::varied, seed, lookalike, 0.4, 1.2, tex->names());
    sg::sim::SimScene scene;
    try {
      scene = sg::sim::generate_scene(rig, *tex, ps.options, seed);
    } catch (const std::runtime_error&) {
      continue;
    }
    sg::locate::WorkpieceModel model;
    try {  // the model from a photo of the part under this scene's light, as the benchmark's
      model =
          sg::sim::build_photo_model(tex, ps.part, scene, sg::sim::sim_model_spec(ps.part), seed);
    } catch (const std::invalid_argument&) {
      continue;  // too little texture on the face for a model (e.g. a small cardboard face)
    }
    sg::locate::Locator loc(std::move(model), rig);
    const auto pair = renderer.render(scene, 0, 2);
    const auto r = loc.locate(pair.left, pair.right);
    const auto s = sg::sim::score_scene(r, scene);
    ++run.scenes;
    EXPECT_EQ(s.false_detections, 0) << "seed " << seed;
    EXPECT_LE(r.instances.size(), ps.options.workpieces.size()) << "seed " << seed;
    if (!r.found) {
      EXPECT_NE(r.reason, sg::locate::Reason::none);
      EXPECT_NE(r.reason, sg::locate::Reason::ambiguous);
    }
    for (const auto& e : s.errors) {
      EXPECT_LT(e.position_m, 0.004) << "seed " << seed;
      EXPECT_LT(e.rotation_rad * 180 / CV_PI, 2.0) << "seed " << seed;
    }
    run.parts += s.workpieces;
    run.detected += s.detected;
  }
  return run;
}

TEST(LocateHeldOut, VariedPoolScenes) {
  std::vector<uint64_t> seeds;
  for (uint64_t s = 50200; s < 50206; ++s) seeds.push_back(s);
  sg::tools::seed_set("report", seeds.front(), seeds.size());  // held out: not the tuning set
  const SceneTally run = locate_scenes(seeds, false);
  EXPECT_GE(run.scenes, 5);
  std::printf("held-out varied scenes: %d of %d parts found\n", run.detected, run.parts);
  // Today's floor: with shadows and highlights locate finds about a third to a half of the parts
  // (BENCHMARKS.md, "Cell: locate"); three of these six with the second, finer pass.
  EXPECT_GE(run.detected, 2);
}

// A second box with the same face: two instances, or fewer, never a wrong pose.
TEST(LocateHeldOut, LookAlikeGivesTwoInstancesOrNoWrongOne) {
  std::vector<uint64_t> seeds;
  for (uint64_t s = 50300; s < 50304; ++s) seeds.push_back(s);
  sg::tools::seed_set("report", seeds.front(), seeds.size());
  const SceneTally run = locate_scenes(seeds, true);
  EXPECT_GE(run.scenes, 3);
  std::printf("look-alike scenes: %d of %d parts found\n", run.detected, run.parts);
  EXPECT_GT(run.detected, 0);
}

}  // namespace
