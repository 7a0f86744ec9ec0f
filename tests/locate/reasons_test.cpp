// Why locate turned a candidate down: each check names its own reason, the left-right
// disagreement is a number, and the fallback from the left face and the stereo matches gives the
// pose when the two aligned faces are not allowed to disagree at all.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <memory>
#include <set>
#include <string>

#include "locate/locator.hpp"
#include "sim/default_rig.hpp"
#include "sim/locate_score.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"
#include "sim/workpiece_reference.hpp"

namespace {

using sg::locate::LocateOptions;
using sg::locate::Reason;

struct Bench {
  std::shared_ptr<const sg::sim::TextureSet> tex = std::make_shared<const sg::sim::TextureSet>();
  sg::sim::WorkpieceSpec part;
  sg::locate::WorkpieceModel model =
      sg::sim::build_sim_model(tex, part, sg::sim::sim_model_spec(part));
  sg::calib::StereoCalibration rig = sg::sim::default_rig();
  sg::sim::SimScene scene;
  sg::sim::RenderedPair pair;
  Bench() {
    sg::sim::SceneOptions so;
    so.min_distance = 0.45;
    so.max_distance = 0.6;
    so.min_clutter = so.max_clutter = 0;
    scene = sg::sim::generate_scene(rig, *tex, so, 7001);
    pair = sg::sim::StereoRenderer(rig, tex).render(scene, 0, 2);
  }
  sg::locate::LocateResult locate(const LocateOptions& o, const cv::Mat* right = nullptr) const {
    sg::locate::Locator loc(model, rig, cv::Affine3d::Identity(), o);
    return loc.locate(pair.left, right ? *right : pair.right);
  }
};

const Bench& bench() {
  static const Bench b;
  return b;
}

void expect_only(const sg::locate::LocateResult& r, Reason why) {
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.reason, why) << "got " << to_string(r.reason);
  ASSERT_FALSE(r.rejected_reasons.empty());
  EXPECT_EQ(r.rejected_reasons.size(), r.rejected.size());
  EXPECT_EQ(r.rejected_outlines.size(), r.rejected.size());
  bool seen = false;
  for (size_t i = 0; i < r.rejected.size(); ++i)
    if (r.rejected_reasons[i] == why) {
      seen = true;
      EXPECT_NE(r.rejected[i].find(to_string(why)), std::string::npos) << r.rejected[i];
    }
  EXPECT_TRUE(seen);
}

TEST(LocateReasons, EveryReasonHasItsOwnName) {
  std::set<std::string> names;
  const Reason all[] = {Reason::none,
                        Reason::no_match,
                        Reason::too_few_inliers,
                        Reason::ambiguous,
                        Reason::out_of_depth_range,
                        Reason::implausible_outline,
                        Reason::left_alignment_failed,
                        Reason::few_stereo_matches,
                        Reason::no_pose,
                        Reason::right_alignment_failed,
                        Reason::stereo_disagreement,
                        Reason::not_planar,
                        Reason::high_reprojection,
                        Reason::centre_mismatch,
                        Reason::uncertain_pose};
  for (Reason r : all) names.insert(to_string(r));
  EXPECT_EQ(names.size(), std::size(all));
}

// The part is found with both faces aligned, and the disagreement is reported.
TEST(LocateReasons, FoundWithBothFacesAndTheirDisagreement) {
  const auto r = bench().locate({});
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.instances[0].pose_source, "both_faces");
  EXPECT_GE(r.instances[0].lr_disagreement_px, 0.0);
  EXPECT_LE(r.instances[0].lr_disagreement_px, LocateOptions{}.max_lr_disagreement_px);
}

// No disagreement allowed and no fallback: the two faces' misfit is the reason, with its number.
TEST(LocateReasons, DisagreementWithoutFallbackIsStereoDisagreement) {
  LocateOptions o;
  o.max_lr_disagreement_px = 0;
  o.stereo_fallback = false;
  const auto r = bench().locate(o);
  expect_only(r, Reason::stereo_disagreement);
  bool number = false;
  for (const auto& line : r.rejected)
    number = number || line.find("left-right disagreement 0.") != std::string::npos;
  EXPECT_TRUE(number);
}

// The same with the fallback: the pose from the left face and the stereo matches, still accurate.
TEST(LocateReasons, FallbackFromLeftFaceAndStereoMatches) {
  LocateOptions o;
  o.max_lr_disagreement_px = 0;
  o.stereo_fallback = true;
  const auto r = bench().locate(o);
  ASSERT_TRUE(r.found) << (r.rejected.empty() ? "" : r.rejected[0]);
  EXPECT_EQ(r.instances[0].pose_source, "left_face_and_stereo_points");
  const auto s = sg::sim::score_scene(r, bench().scene);
  ASSERT_EQ(s.detected, 1);
  EXPECT_EQ(s.false_detections, 0);
  EXPECT_LT(s.errors[0].position_m, 0.002);
  EXPECT_LT(s.errors[0].rotation_rad * 180 / CV_PI, 1.0);
}

// The model's neighbours from an LSH index instead of brute force: the same part, as accurate.
TEST(LocateReasons, LshIndexFindsThePartToo) {
  LocateOptions o;
  o.lsh_index = true;
  const auto r = bench().locate(o);
  ASSERT_TRUE(r.found) << (r.rejected.empty() ? "" : r.rejected[0]);
  const auto s = sg::sim::score_scene(r, bench().scene);
  ASSERT_EQ(s.detected, 1);
  EXPECT_LT(s.errors[0].position_m, 0.002);
  EXPECT_LT(s.errors[0].rotation_rad * 180 / CV_PI, 1.0);
}

TEST(LocateReasons, NotPlanar) {
  LocateOptions o;
  o.max_plane_rms = 1e-7;
  expect_only(bench().locate(o), Reason::not_planar);
}

TEST(LocateReasons, HighReprojection) {
  LocateOptions o;
  o.max_reprojection_px = 1e-4;
  // (The plane view's candidates have no keypoints to reproject: it would find the part.)
  o.plane_view.enabled = false;
  expect_only(bench().locate(o), Reason::high_reprojection);
}

TEST(LocateReasons, UncertainPose) {
  LocateOptions o;
  o.max_sigma_position = 1e-5;
  const auto r = bench().locate(o);
  expect_only(r, Reason::uncertain_pose);
  bool number = false;
  for (const auto& line : r.rejected) number = number || line.find(" mm, ") != std::string::npos;
  EXPECT_TRUE(number);
}

TEST(LocateReasons, CentreMismatch) {
  LocateOptions o;
  o.max_centre_disagreement = 0;
  expect_only(bench().locate(o), Reason::centre_mismatch);
}

// A right image without texture: nothing matches along the rows.
TEST(LocateReasons, FlatRightImageIsFewStereoMatches) {
  const cv::Mat flat(bench().pair.right.size(), bench().pair.right.type(), cv::Scalar::all(128));
  expect_only(bench().locate({}, &flat), Reason::few_stereo_matches);
}

}  // namespace
