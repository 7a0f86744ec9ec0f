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

#include "locate/workpiece_model.hpp"
#include "scene_pool.hpp"
#include "seed_sets.hpp"
#include "sim/default_rig.hpp"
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
inline bool make_pool_case(uint64_t seed, PoolCase& c) {
  const auto& tex = pool_textures();
  const auto rig = sim::default_rig();
  tools::seed_set("tuning", seed, 1);
  c.drawn = tools::draw_scene(tools::Pool::varied, seed, false, 0.4, 1.2, tex->names());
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

}  // namespace sg::test
