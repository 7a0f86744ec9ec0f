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
#include <optional>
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

// A case's pair rectified, and its support plane over the whole image.
struct Rectified {
  cv::Mat left, right;
  std::optional<sg::locate::SupportPlane> plane;
  double plane_ms = 0;  // wall time of support_plane, for the reader
};
Rectified rectified(const Case& c, const sg::locate::LocateOptions& lo) {
  const auto rig = sg::sim::default_rig();
  const sg::stereo::Rectifier rectifier(rig);
  const sg::stereo::RectifiedRig cam(rig);
  Rectified out;
  out.left = rectifier.rectify_grey(sg::stereo::Rectifier::Camera::left, c.pair.left);
  out.right = rectifier.rectify_grey(sg::stereo::Rectifier::Camera::right, c.pair.right);
  const auto t0 = std::chrono::steady_clock::now();
  out.plane = sg::locate::support_plane(
      out.left, out.right, cv::Rect(0, 0, out.left.cols, out.left.rows), cam.disparity(lo.z_max),
      cam.disparity(lo.z_min), cam, lo.plane_view);
  out.plane_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

TEST(PlaneView, SupportPlaneIsTheTable) {
  const auto rig = sg::sim::default_rig();
  const sg::stereo::RectifiedRig cam(rig);
  const sg::locate::LocateOptions lo;
  int tried = 0;
  for (const uint64_t seed : kSeeds) {
    Case c;
    if (!make_case(seed, c)) continue;
    ++tried;
    const auto plane = rectified(c, lo).plane;
    ASSERT_TRUE(plane.has_value()) << seed;
    // The table in the rectified frame: its z axis up (towards the camera), through its origin.
    const cv::Affine3d T = cv::Affine3d(cam.R1(), cv::Vec3d()) * c.scene.T_cam_table;
    const cv::Vec3d up = T.rotation() * cv::Vec3d(0, 0, 1);
    const double angle = std::acos(std::min(1.0, -plane->normal.dot(up))) * 180 / CV_PI;
    const double distance = -up.dot(T.translation());
    // The normal's reported 1-sigma (its covariance is of rank 2: the trace holds both axes).
    const double sigma_deg =
        std::sqrt(plane->covariance(0, 0) + plane->covariance(1, 1) + plane->covariance(2, 2)) *
        180 / CV_PI;
    const double sigma_distance = std::sqrt(plane->covariance(3, 3));
    std::printf(
        "seed %llu: plane %.3f deg off (sigma %.3f), distance %.4f m (true %.4f, sigma %.4f), "
        "share %.2f\n",
        static_cast<unsigned long long>(seed), angle, sigma_deg, plane->distance, distance,
        sigma_distance, plane->share);
    EXPECT_LT(angle, 2.0) << seed;
    // Its reported sigma holds the error (within 3 sigma; without the fit's window sharing or
    // its sigma_scale it would be 2.2-13x too small here).
    EXPECT_LT(angle, 3 * sigma_deg) << seed;
    EXPECT_LT(std::abs(plane->distance - distance), 3 * sigma_distance + 0.0005) << seed;
    EXPECT_NEAR(plane->distance, distance, 0.01 * distance) << seed;
  }
  EXPECT_GE(tried, 3);
}

TEST(PlaneView, ProposesTheFaceNearItsTrueOutline) {
  const auto rig = sg::sim::default_rig();
  const sg::stereo::RectifiedRig cam(rig);
  const sg::locate::LocateOptions lo;
  int tried = 0, proposed = 0;
  for (const uint64_t seed : kSeeds) {
    Case c;
    if (!make_case(seed, c)) continue;
    ++tried;
    const Rectified rp = rectified(c, lo);
    ASSERT_TRUE(rp.plane.has_value()) << seed;
    const auto t1 = std::chrono::steady_clock::now();
    const auto dets = sg::locate::plane_view_candidates(
        c.model, rp.left, cv::Rect(0, 0, rp.left.cols, rp.left.rows), cam, *rp.plane, lo.z_min,
        lo.z_max, lo.plane_view);
    // (Wall time, for the reader: no bound is asserted on it.)
    std::printf(
        "seed %llu: plane %.1f ms, search %.1f ms\n", static_cast<unsigned long long>(seed),
        rp.plane_ms,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count());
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
  const sg::locate::LocateOptions on;
  ASSERT_TRUE(on.plane_view.enabled);  // on by default
  const auto r = sg::test::rescued_by(kSeeds, plane_view_off(), on, "plane_view");
  std::printf("found in the plane view: %d of %d the other stages missed\n", r.found, r.missed);
  EXPECT_GE(r.missed, 3);
  EXPECT_GE(r.found, r.missed - 1);
}

// The same scenes with the part taken away (the clutter stays: boxes of every texture and size,
// lying on the same table): the plane view must give no pose.
TEST(PlaneView, NoPoseWithoutThePart) {
  const auto w = sg::test::no_pose_without_part(kSeeds, "(plane view)");
  std::printf("scenes without the part: %d, plane-view candidates turned down: %d\n", w.tried,
              w.rejected_by_pass);
  EXPECT_GE(w.tried, 3);
  EXPECT_GT(w.rejected_by_pass, 0);  // the stage ran and proposed something to turn down
}

// A caller may skip the search on a pair (Locator::PlaneViewSearch::skip, the daemon's pairs
// between two plane views while nothing is found): then the part only the plane view finds is
// not found, and no plane-view candidate is proposed.
TEST(PlaneView, SkippedWhenTheCallerAsks) {
  using Search = sg::locate::Locator::PlaneViewSearch;
  int checked = 0;
  for (const uint64_t seed : kSeeds) {
    Case c;
    if (!make_case(seed, c)) continue;
    sg::locate::Locator loc(c.model, sg::sim::default_rig(), cv::Affine3d::Identity(), {});
    const auto with = loc.locate(c.pair.left, c.pair.right, Search::if_enabled);
    // The first scene whose part only the plane view finds (it runs when nothing else found one).
    if (!with.found || with.instances[0].found_by != "plane_view") continue;
    const auto without = loc.locate(c.pair.left, c.pair.right, Search::skip);
    EXPECT_FALSE(without.found) << seed;
    for (const std::string& why : without.rejected)
      EXPECT_EQ(why.find("(plane view)"), std::string::npos) << seed << ": " << why;
    ++checked;
    break;
  }
  EXPECT_EQ(checked, 1);
}

}  // namespace
