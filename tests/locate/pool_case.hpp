// One scene of the accuracy benchmark's varied pool (tools/locate-accuracy/scene_pool.hpp) as the
// stage tests of tests/locate use it: drawn from a tuning seed, the model taught from a photo of
// the part, the pair rendered with the true rig; and the face's true outline to compare a
// stage's proposal with.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "locate/locator.hpp"
#include "locate/workpiece_model.hpp"
#include "scene_pool.hpp"
#include "seed_sets.hpp"
#include "sim/default_rig.hpp"
#include "sim/locate_score.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"
#include "sim/workpiece_photo.hpp"
#include "sim/workpiece_reference.hpp"
#include "stereo/triangulate.hpp"

namespace sg::test {

inline const std::shared_ptr<const sim::TextureSet>& pool_textures() {
  static const auto tex = std::make_shared<const sim::TextureSet>();
  return tex;
}

struct PoolCase {
  tools::PoolScene drawn;
  sim::SimScene scene;
  locate::WorkpieceModel model;
  sim::RenderedPair pair;
};

// False when the seed's scene has no place for the part or its photo cannot be taught.
// lean_deg: the part propped on one edge (SceneOptions::workpiece_lean_deg).
inline bool make_leaning_pool_case(uint64_t seed, double lean_deg, PoolCase& c) {
  const auto& tex = pool_textures();
  const auto rig = sim::default_rig();
  tools::seed_set("tuning", seed, 1);
  c.drawn = tools::draw_scene(tools::Pool::varied, seed, false, 0.4, 1.2, tex->names());
  c.drawn.options.workpiece_lean_deg = lean_deg;
  const tools::PoolScene& ps = c.drawn;
  try {
    c.scene = sim::generate_scene(rig, *tex, ps.options, seed);
    c.model = sim::build_photo_model(tex, ps.part, c.scene, sim::sim_model_spec(ps.part), seed);
  } catch (const std::exception&) {
    return false;
  }
  c.pair = sim::StereoRenderer(rig, tex).render(c.scene, 0, 2);
  return true;
}
inline bool make_pool_case(uint64_t seed, PoolCase& c) {
  return make_leaning_pool_case(seed, 0, c);
}

// The part's face corners in the rectified left image.
inline std::vector<cv::Point2f> true_face_outline(const PoolCase& c,
                                                  const stereo::RectifiedRig& cam) {
  cv::Affine3d T;
  for (const auto& ob : c.scene.objects)
    if (ob.workpiece) T = cv::Affine3d(cam.R1(), cv::Vec3d()) * ob.T_cam_obj;
  std::vector<cv::Point2f> truth;
  for (const auto& q : c.model.face_corners())
    truth.emplace_back(cam.project(T * cv::Vec3d(q.x, q.y, q.z)));
  return truth;
}

// The largest corner distance (px) between an outline and the truth, over the 4 rotations of
// the corner order (a near-square face may be proposed turned; ECC tells).
inline double corner_error(const std::vector<cv::Point2f>& a,
                           const std::vector<cv::Point2f>& truth) {
  double best = 1e9;
  for (int s = 0; s < 4; ++s) {
    double e = 0;
    for (int i = 0; i < 4; ++i) e = std::max(e, double(cv::norm(a[(i + s) % 4] - truth[i])));
    best = std::min(best, e);
  }
  return best;
}

// The case's scene with the part taken away (the clutter stays), rendered; false when it has no
// place.
inline bool render_without_part(uint64_t seed, const PoolCase& c, sim::RenderedPair& pair) {
  tools::PoolScene empty = c.drawn;
  empty.options.workpieces.clear();
  const auto rig = sim::default_rig();
  try {
    const sim::SimScene scene = sim::generate_scene(rig, *pool_textures(), empty.options, seed);
    pair = sim::StereoRenderer(rig, pool_textures()).render(scene, 0, 2);
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

// A part the later stage `found_by` found where the earlier ones did not: no false pose, one
// instance, and when found, within the far/small group's per-part bounds (4 mm, 2 deg) and with
// no keypoint inliers. True when found.
inline bool expect_found_by(const locate::LocateResult& r, const PoolCase& c,
                            const std::string& found_by, uint64_t seed) {
  const auto sc = sim::score_scene(r, c.scene);
  EXPECT_EQ(sc.false_detections, 0) << seed;
  EXPECT_LE(r.instances.size(), 1u) << seed;  // one face, not one per candidate
  if (!r.found) return false;
  EXPECT_EQ(sc.detected, 1) << seed;
  if (sc.detected != 1) return false;
  EXPECT_LT(sc.errors[0].position_m, 0.004) << seed;
  EXPECT_LT(sc.errors[0].rotation_rad * 180 / CV_PI, 2.0) << seed;
  EXPECT_EQ(r.instances[0].found_by, found_by) << seed;
  EXPECT_EQ(r.instances[0].inliers, 0) << seed;
  return true;
}

// Over `seeds`: each case located with `before` (the later stage off) and, where that found
// nothing, with `after`; every result checked (expect_found_by). How many `before` missed and
// how many of those `after` found.
struct Rescued {
  int missed = 0, found = 0;
};
inline Rescued rescued_by(const std::vector<uint64_t>& seeds, const locate::LocateOptions& before,
                          const locate::LocateOptions& after, const std::string& found_by) {
  const auto rig = sim::default_rig();
  Rescued out;
  for (const uint64_t seed : seeds) {
    PoolCase c;
    if (!make_pool_case(seed, c)) continue;
    const auto r0 = locate::Locator(c.model, rig, cv::Affine3d::Identity(), before)
                        .locate(c.pair.left, c.pair.right);
    EXPECT_EQ(sim::score_scene(r0, c.scene).false_detections, 0) << seed;
    if (r0.found) continue;  // found without the stage: nothing to show here
    ++out.missed;
    const auto r1 = locate::Locator(c.model, rig, cv::Affine3d::Identity(), after)
                        .locate(c.pair.left, c.pair.right);
    if (expect_found_by(r1, c, found_by, seed)) ++out.found;
  }
  return out;
}

// Over `seeds`: each case's scene without the part, located with the defaults: no pose. How
// many scenes were tried and how many rejected lines name `pass` (e.g. "(outline)").
struct WithoutPart {
  int tried = 0, rejected_by_pass = 0;
};
inline WithoutPart no_pose_without_part(const std::vector<uint64_t>& seeds,
                                        const std::string& pass) {
  const auto rig = sim::default_rig();
  WithoutPart out;
  for (const uint64_t seed : seeds) {
    PoolCase c;
    if (!make_pool_case(seed, c)) continue;
    sim::RenderedPair pair;
    if (!render_without_part(seed, c, pair)) continue;
    const auto r = locate::Locator(c.model, rig).locate(pair.left, pair.right);
    ++out.tried;
    EXPECT_FALSE(r.found) << seed;
    EXPECT_TRUE(r.instances.empty()) << seed;
    for (const auto& line : r.rejected)
      if (line.find(pass) != std::string::npos) ++out.rejected_by_pass;
  }
  return out;
}

}  // namespace sg::test
