// Plane-view candidates (locate stage 3e): a small or far face that neither the keypoints nor the
// outlines find is searched for on the support plane. Scenes of the accuracy benchmark's varied
// pool with the model from a photo of the part and the true rig; tuning seeds outside the ranges
// the stage was tuned on (7200-7247, 7400-7495). Checked: the support plane is the generated
// table; the stage proposes the face near its true outline; locate then finds the part within
// the far/small bounds where the other stages found nothing; never a false pose, also with the
// part taken away.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "locate/locate_stages.hpp"
#include "locate/locator.hpp"
#include "pool_case.hpp"
#include "sim/default_rig.hpp"
#include "sim/locate_score.hpp"
#include "stereo/rectifier.hpp"

namespace {

using sg::test::corner_error;
using Case = sg::test::PoolCase;
const auto& make_case = sg::test::make_pool_case;
const auto& textures = sg::test::pool_textures;

sg::locate::LocateOptions plane_view_off() {
  sg::locate::LocateOptions o;
  o.plane_view.enabled = false;
  return o;
}

// Seeds (tuning set, outside the ranges the stage was tuned on) whose part neither the keypoint
// passes nor the outlines find.
const std::vector<uint64_t> kSeeds = {7318, 7330, 7343, 7347};

TEST(PlaneView, SupportPlaneIsTheTable) {
  const auto rig = sg::sim::default_rig();
  const sg::stereo::Rectifier rectifier(rig);
  const sg::stereo::RectifiedRig cam(rig);
  const sg::locate::LocateOptions lo;
  int tried = 0;
  for (const uint64_t seed : kSeeds) {
    Case c;
    if (!make_case(seed, c)) continue;
    ++tried;
    const cv::Mat l = rectifier.rectify_grey(sg::stereo::Rectifier::Camera::left, c.pair.left);
    const cv::Mat r = rectifier.rectify_grey(sg::stereo::Rectifier::Camera::right, c.pair.right);
    const double d_max = cam.disparity(lo.z_min), d_min = cam.disparity(lo.z_max);
    const auto plane = sg::locate::support_plane(l, r, cv::Rect(0, 0, l.cols, l.rows), d_min, d_max,
                                                 cam, lo.plane_view);
    ASSERT_TRUE(plane.has_value()) << seed;
    // The table in the rectified frame: its z axis up (towards the camera), through its origin.
    const cv::Affine3d T = cv::Affine3d(cam.R1(), cv::Vec3d()) * c.scene.T_cam_table;
    const cv::Vec3d up = T.rotation() * cv::Vec3d(0, 0, 1);
    const double angle = std::acos(std::min(1.0, -plane->normal.dot(up))) * 180 / CV_PI;
    const double distance = -up.dot(T.translation());
    std::printf("seed %llu: plane %.2f deg off, distance %.4f m (true %.4f), share %.2f\n",
                static_cast<unsigned long long>(seed), angle, plane->distance, distance,
                plane->share);
    EXPECT_LT(angle, 2.0) << seed;
    EXPECT_NEAR(plane->distance, distance, 0.01 * distance) << seed;
  }
  EXPECT_GE(tried, 3);
}

TEST(PlaneView, ProposesTheFaceNearItsTrueOutline) {
  const auto rig = sg::sim::default_rig();
  const sg::stereo::Rectifier rectifier(rig);
  const sg::stereo::RectifiedRig cam(rig);
  const sg::locate::LocateOptions lo;
  int tried = 0, proposed = 0;
  for (const uint64_t seed : kSeeds) {
    Case c;
    if (!make_case(seed, c)) continue;
    ++tried;
    const cv::Mat l = rectifier.rectify_grey(sg::stereo::Rectifier::Camera::left, c.pair.left);
    const cv::Mat r = rectifier.rectify_grey(sg::stereo::Rectifier::Camera::right, c.pair.right);
    const cv::Rect all(0, 0, l.cols, l.rows);
    const auto t0 = std::chrono::steady_clock::now();
    const auto plane = sg::locate::support_plane(l, r, all, cam.disparity(lo.z_max),
                                                 cam.disparity(lo.z_min), cam, lo.plane_view);
    ASSERT_TRUE(plane.has_value()) << seed;
    const auto t1 = std::chrono::steady_clock::now();
    const auto dets = sg::locate::plane_view_candidates(c.model, l, all, cam, *plane, lo.z_min,
                                                        lo.z_max, lo.plane_view);
    const auto t2 = std::chrono::steady_clock::now();
    // (Wall time, for the reader: no bound is asserted on it.)
    std::printf("seed %llu: plane %.1f ms, search %.1f ms\n", static_cast<unsigned long long>(seed),
                std::chrono::duration<double, std::milli>(t1 - t0).count(),
                std::chrono::duration<double, std::milli>(t2 - t1).count());
    EXPECT_LE(static_cast<int>(dets.size()), lo.plane_view.max_candidates);
    const std::vector<cv::Point2f> truth = sg::test::true_face_outline(c, cam);
    const double size = std::sqrt(cv::contourArea(truth));
    double best = 1e9;
    for (const auto& d : dets) best = std::min(best, corner_error(d.outline, truth));
    std::printf("seed %llu: face %.0f px, %zu candidates, nearest %.2f px off\n",
                static_cast<unsigned long long>(seed), size, dets.size(), best);
    // Near enough for ECC to take it from there: within a fifth of the face's size.
    if (best < 0.2 * size) ++proposed;
  }
  EXPECT_GE(tried, 3);
  EXPECT_GE(proposed, tried - 1);
}

TEST(PlaneView, LocateFindsWhatTheOtherStagesMiss) {
  const auto rig = sg::sim::default_rig();
  int missed = 0, found = 0;
  for (const uint64_t seed : kSeeds) {
    Case c;
    if (!make_case(seed, c)) continue;
    const auto r0 = sg::locate::Locator(c.model, rig, cv::Affine3d::Identity(), plane_view_off())
                        .locate(c.pair.left, c.pair.right);
    EXPECT_EQ(sg::sim::score_scene(r0, c.scene).false_detections, 0) << seed;
    if (r0.found) continue;  // found without the plane view: nothing to show here
    ++missed;
    const sg::locate::LocateOptions on;
    ASSERT_TRUE(on.plane_view.enabled);  // on by default
    const auto r1 = sg::locate::Locator(c.model, rig, cv::Affine3d::Identity(), on)
                        .locate(c.pair.left, c.pair.right);
    const auto sc = sg::sim::score_scene(r1, c.scene);
    EXPECT_EQ(sc.false_detections, 0) << seed;
    EXPECT_LE(r1.instances.size(), 1u) << seed;
    if (!r1.found) continue;
    ASSERT_EQ(sc.detected, 1) << seed;
    // The far/small bounds of the accuracy targets, per part.
    EXPECT_LT(sc.errors[0].position_m, 0.004) << seed;
    EXPECT_LT(sc.errors[0].rotation_rad * 180 / CV_PI, 2.0) << seed;
    EXPECT_EQ(r1.instances[0].found_by, "plane_view") << seed;
    EXPECT_EQ(r1.instances[0].inliers, 0) << seed;
    ++found;
  }
  std::printf("found in the plane view: %d of %d the other stages missed\n", found, missed);
  EXPECT_GE(missed, 3);
  EXPECT_GE(found, missed - 1);
}

// The same scenes with the part taken away (the clutter stays: boxes of every texture and size,
// lying on the same table): the plane view must give no pose.
TEST(PlaneView, NoPoseWithoutThePart) {
  const auto rig = sg::sim::default_rig();
  int tried = 0, seen = 0;
  for (const uint64_t seed : kSeeds) {
    Case c;
    if (!make_case(seed, c)) continue;
    sg::tools::PoolScene empty = c.drawn;
    empty.options.workpieces.clear();
    sg::sim::SimScene scene;
    try {
      scene = sg::sim::generate_scene(rig, *textures(), empty.options, seed);
    } catch (const std::exception&) {
      continue;
    }
    const auto pair = sg::sim::StereoRenderer(rig, textures()).render(scene, 0, 2);
    const auto r = sg::locate::Locator(c.model, rig).locate(pair.left, pair.right);
    ++tried;
    EXPECT_FALSE(r.found) << seed;
    EXPECT_TRUE(r.instances.empty()) << seed;
    for (const auto& line : r.rejected)
      if (line.find("(plane view)") != std::string::npos) ++seen;
  }
  std::printf("scenes without the part: %d, plane-view candidates turned down: %d\n", tried, seen);
  EXPECT_GE(tried, 3);
  EXPECT_GT(seen, 0);  // the stage ran and proposed something to turn down
}

}  // namespace
