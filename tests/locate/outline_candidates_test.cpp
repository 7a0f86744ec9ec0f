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
  sg::locate::LocateOptions off;
  off.outline.enabled = false;
  off.plane_view.enabled = false;  // (the stage after the outlines: plane_view_test.cpp)
  sg::locate::LocateOptions on;
  ASSERT_TRUE(on.outline.enabled);  // on by default
  on.plane_view.enabled = false;
  const auto r = sg::test::rescued_by(kSeeds, off, on, "outline");
  std::printf("found by their outline: %d of %d the keypoints missed\n", r.found, r.missed);
  EXPECT_GE(r.missed, 3);
  EXPECT_GE(r.found, 3);
}

// The same scenes with the part taken away (its look-alikes in the clutter stay: boxes of every
// texture and size), the model still the part's: the outlines must give no pose.
TEST(OutlineCandidates, NoPoseWithoutThePart) {
  const auto w = sg::test::no_pose_without_part(kSeeds, "(outline)");
  std::printf("scenes without the part: %d, outline candidates turned down: %d\n", w.tried,
              w.rejected_by_pass);
  EXPECT_GE(w.tried, 4);
  EXPECT_GT(w.rejected_by_pass, 0);  // the stage ran and proposed something to turn down
}

}  // namespace
