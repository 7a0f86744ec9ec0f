// Generated scenes with known truth: rectify, SURF_FREAK matches, epipolar filter, region
// matching, triangulation. Points whose ray meets a workpiece must agree with the true surface
// depth within their depth uncertainty (dZ = Z^2 / (f B) * dd).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>

#include "features/extractor.hpp"
#include "features/matching.hpp"
#include "sim/default_rig.hpp"
#include "sim/ray_cast.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"
#include "stereo/rectifier.hpp"
#include "stereo/stereo_matcher.hpp"
#include "stereo/triangulate.hpp"

namespace sg::stereo {

TEST(SimScenes, TriangulatedWorkpiecePointsAgreeWithTruthWithinTheirUncertainty) {
  const calib::StereoCalibration rig = sim::default_rig();
  auto tex = std::make_shared<const sim::TextureSet>();
  const sim::StereoRenderer renderer(rig, tex);
  const Rectifier rect(rig);
  const RectifiedRig tri(rect.calibration());
  const cv::Matx33d R1t = cv::Matx33d(rect.calibration().R1).t();
  const double f = tri.focal(), cx = rect.calibration().P1.at<double>(0, 2),
               cy = rect.calibration().P1.at<double>(1, 2);
  auto ex = features::make_extractor(features::Detector::surf, features::Descriptor::freak);
  sim::SceneOptions so;
  so.random_workpieces = 1;
  StereoMatchOptions mo;
  mo.epipolar = limits_for_depth_range(f, tri.baseline(), 0.3, 1.3);
  int on_work = 0, within_3sigma = 0, within_1sigma = 0;
  std::vector<double> abs_err;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    const sim::SimScene scene = sim::generate_scene(rig, *tex, so, seed);
    const sim::RenderedPair raw = renderer.render(scene);
    const RectifiedPair p = rect.rectify(raw.left, raw.right);
    const auto fl = ex.extract(p.left), fr = ex.extract(p.right);
    const auto dm = features::match_descriptors(fl.descriptors, fr.descriptors, ex.norm());
    std::vector<PointPair> pairs;
    for (const auto& m : dm)
      pairs.push_back({fl.keypoints[size_t(m.queryIdx)].pt, fr.keypoints[size_t(m.trainIdx)].pt});
    const StereoMatchResult res = match_stereo(p.left, p.right, pairs, mo);
    for (const auto& k : res.kept) {
      const cv::Vec3d ray = R1t * cv::Vec3d((k.xl - cx) / f, (k.yl - cy) / f, 1.0);
      const sim::RayHit hit = sim::cast_ray(scene, {0, 0, 0}, ray);
      if (hit.object < 0 || !scene.objects[size_t(hit.object)].workpiece) continue;
      const Triangulated t = tri.triangulate(k.xl, k.yl, k.disparity, k.disparity_sigma);
      ASSERT_TRUE(t.valid);
      const double err = std::abs(t.p.z - hit.point.z);
      ++on_work;
      within_3sigma += err <= 3 * t.sigma_z;
      within_1sigma += err <= t.sigma_z;
      abs_err.push_back(err);
    }
  }
  ASSERT_GE(on_work, 40);
  std::sort(abs_err.begin(), abs_err.end());
  const double f3 = double(within_3sigma) / on_work, f1 = double(within_1sigma) / on_work;
  std::printf(
      "workpiece points %d: |dZ| median %.2f mm, within 1 sigma %.1f %%, within 3 sigma %.1f %%\n",
      on_work, 1000 * abs_err[abs_err.size() / 2], 100 * f1, 100 * f3);
  EXPECT_GE(f3, 0.95);
  EXPECT_GE(f1, 0.55);  // the uncertainty is not inflated: most errors are inside one sigma
}

}  // namespace sg::stereo
