// Outline candidates (locate stage 3d): a face that the keypoints miss (plain, small or seen
// steeply) is found from its outline. Scenes of the accuracy benchmark's varied pool with the
// model from a photo of the part and the true rig; seeds outside the tuning range the stage was
// tuned on (7200-7247). Checked: the stage proposes the face's true outline, and locate then
// finds the part within the far/small bounds where the keypoints alone found nothing; never a
// false pose, also with the part taken away.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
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

// Seeds (tuning set, past the range the stage was tuned on) whose part the keypoint passes miss.
const std::vector<uint64_t> kSeeds = {7311, 7319, 7341, 7370, 7374};

TEST(OutlineCandidates, ProposesThePlainFacesTrueOutline) {
  const auto rig = sg::sim::default_rig();
  const sg::stereo::Rectifier rectifier(rig);
  const sg::stereo::RectifiedRig cam(rig);
  int tried = 0, proposed = 0;
  for (const uint64_t seed : kSeeds) {
    Case c;
    if (!make_case(seed, c)) continue;
    ++tried;
    const cv::Mat left = rectifier.rectify_grey(sg::stereo::Rectifier::Camera::left, c.pair.left);
    const std::vector<cv::Point2f> truth = sg::test::true_face_outline(c, cam);
    const double size = std::sqrt(cv::contourArea(truth));
    const auto dets = sg::locate::outline_candidates(
        c.model, left, cv::Rect(0, 0, left.cols, left.rows), cam, 0.4, 1.2, 12, 1e9, {});
    double best = 1e9;
    for (const auto& d : dets) best = std::min(best, corner_error(d.outline, truth));
    std::printf("seed %llu: face %.0f px, %zu candidates, nearest %.2f px off\n",
                static_cast<unsigned long long>(seed), size, dets.size(), best);
    if (best < std::max(2.0, 0.04 * size)) ++proposed;
  }
  EXPECT_GE(tried, 3);
  EXPECT_GE(proposed, 3);
}

TEST(OutlineCandidates, LocateFindsWhatTheKeypointsMiss) {
  const auto rig = sg::sim::default_rig();
  int missed = 0, found = 0;
  for (const uint64_t seed : kSeeds) {
    Case c;
    if (!make_case(seed, c)) continue;
    sg::locate::LocateOptions off;
    off.outline.enabled = false;
    off.plane_view.enabled = false;  // (the stage after the outlines: tests/plane_view_test.cpp)
    const auto r0 = sg::locate::Locator(c.model, rig, cv::Affine3d::Identity(), off)
                        .locate(c.pair.left, c.pair.right);
    EXPECT_EQ(sg::sim::score_scene(r0, c.scene).false_detections, 0) << seed;
    if (r0.found) continue;  // the keypoints found it here: nothing to show
    ++missed;
    sg::locate::LocateOptions on;
    ASSERT_TRUE(on.outline.enabled);  // on by default
    on.plane_view.enabled = false;
    const auto r1 = sg::locate::Locator(c.model, rig, cv::Affine3d::Identity(), on)
                        .locate(c.pair.left, c.pair.right);
    const auto sc = sg::sim::score_scene(r1, c.scene);
    EXPECT_EQ(sc.false_detections, 0) << seed;
    EXPECT_LE(r1.instances.size(), 1u) << seed;  // one face, not one per outline candidate
    if (!r1.found) continue;
    ASSERT_EQ(sc.detected, 1) << seed;
    EXPECT_LT(sc.errors[0].position_m, 0.004) << seed;
    EXPECT_LT(sc.errors[0].rotation_rad * 180 / CV_PI, 2.0) << seed;
    EXPECT_EQ(r1.instances[0].found_by, "outline") << seed;
    EXPECT_EQ(r1.instances[0].inliers, 0) << seed;
    ++found;
  }
  std::printf("found by their outline: %d of %d the keypoints missed\n", found, missed);
  EXPECT_GE(missed, 3);
  EXPECT_GE(found, 3);
}

// The same scenes with the part taken away (its look-alikes in the clutter stay: boxes of every
// texture and size), the model still the part's: the outlines must give no pose.
TEST(OutlineCandidates, NoPoseWithoutThePart) {
  const auto& tex = sg::test::pool_textures();
  const auto rig = sg::sim::default_rig();
  int tried = 0, outline_candidates_seen = 0;
  for (const uint64_t seed : kSeeds) {
    Case c;
    if (!make_case(seed, c)) continue;
    sg::tools::PoolScene empty = c.drawn;
    empty.options.workpieces.clear();
    sg::sim::SimScene scene;
    try {
      scene = sg::sim::generate_scene(rig, *tex, empty.options, seed);
    } catch (const std::exception&) {
      continue;
    }
    const auto pair = sg::sim::StereoRenderer(rig, tex).render(scene, 0, 2);
    const auto r = sg::locate::Locator(c.model, rig).locate(pair.left, pair.right);
    ++tried;
    EXPECT_FALSE(r.found) << seed;
    EXPECT_TRUE(r.instances.empty()) << seed;
    for (const auto& line : r.rejected)
      if (line.find("(outline)") != std::string::npos) ++outline_candidates_seen;
  }
  std::printf("scenes without the part: %d, outline candidates turned down: %d\n", tried,
              outline_candidates_seen);
  EXPECT_GE(tried, 4);
  EXPECT_GT(outline_candidates_seen, 0);  // the stage ran and proposed something to turn down
}

}  // namespace
