// Locate against ground truth: no recognition in noise, and the whole pipeline on generated stereo
// scenes (simulator ground truth, lens distortion on).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>

#include "features/binary_index.hpp"
#include "features/extractor.hpp"
#include "locate/locator.hpp"
#include "sim/default_rig.hpp"
#include "sim/locate_score.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"
#include "sim/workpiece_reference.hpp"

namespace {

struct Fixture {
  std::shared_ptr<const sg::sim::TextureSet> tex = std::make_shared<const sg::sim::TextureSet>();
  sg::sim::WorkpieceSpec part;
  sg::locate::WorkpieceModel model =
      sg::sim::build_sim_model(tex, part, sg::sim::sim_model_spec(part));
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

// What the scene tests share: the default rig, its renderer and a locator of the fixture's
// model, and scenes with the part at 0.45 m to max_distance.
struct SceneBench {
  const Fixture& fx = fixture();
  const sg::calib::StereoCalibration rig = sg::sim::default_rig();
  const sg::sim::StereoRenderer renderer{rig, fx.tex};
  sg::locate::Locator loc{fx.model, rig};
  sg::sim::SceneOptions options(double max_distance) const {
    sg::sim::SceneOptions so;
    so.min_distance = 0.45;
    so.max_distance = max_distance;
    return so;
  }
  // Scene `seed` with the part twice (0.45-0.75 m), its first pair and the whole image's result;
  // none when there is no place for two or the whole image does not find both (not the concern
  // of the tests that track them).
  struct TwoParts {
    sg::sim::SimScene scene;
    sg::sim::RenderedPair pair;
    sg::locate::LocateResult whole;
  };
  std::optional<TwoParts> two_parts(uint64_t seed) {
    sg::sim::SceneOptions so = options(0.75);
    so.workpieces.push_back(so.workpieces.front());
    TwoParts t;
    try {
      t.scene = sg::sim::generate_scene(rig, *fx.tex, so, seed);
    } catch (const std::runtime_error&) {
      return std::nullopt;
    }
    t.pair = renderer.render(t.scene, 0, 2);
    t.whole = loc.locate(t.pair.left, t.pair.right);
    if (sg::sim::score_scene(t.whole, t.scene).detected < 2) return std::nullopt;
    return t;
  }
};

// A degenerate homography (a candidate from a few bad matches) can claim a pitch of thousands of
// pixels per millimetre: alignment refuses it instead of resizing the face to that (a report
// scene once asked for a 26 GB template).
TEST(AlignFace, DegenerateHomographyIsRefusedNotResized) {
  const Fixture& fx = fixture();
  cv::Mat grey(480, 640, CV_8UC1);
  cv::randu(grey, 0, 255);
  for (const double pitch : {500.0, 1e5}) {  // px per face mm
    const cv::Matx33d H(pitch, 0, 320, 0, -pitch, 240, 0, 0, 1);
    const sg::locate::FaceAlignment a = sg::locate::align_face(fx.model, grey, H);
    EXPECT_FALSE(a.ok) << pitch;
  }
  // A sane one on the same noise is tried (and fails on correlation, not on size).
  const cv::Matx33d H(1.0, 0, 320, 0, -1.0, 240, 0, 0, 1);
  EXPECT_FALSE(sg::locate::align_face(fx.model, grey, H).ok);
}

TEST(Recognise, NothingInNoise) {
  const Fixture& fx = fixture();
  cv::Mat img(480, 640, CV_8UC1);
  cv::randu(img, 0, 255);
  cv::GaussianBlur(img, img, {0, 0}, 1.5);
  auto ex = sg::features::make_extractor(fx.model.detector, fx.model.descriptor,
                                         sg::locate::locate_extractor_options());
  const auto f = ex.extract(img);
  sg::locate::RecogniseOptions ro;
  sg::locate::Reason why = sg::locate::Reason::none;
  const auto dets = sg::locate::recognise(
      fx.model, f, sg::locate::match_to_model(fx.model, f, ex.norm(), ro), img.size(), ro, &why);
  EXPECT_TRUE(dets.empty());
  EXPECT_NE(why, sg::locate::Reason::none);
}

// An approximate index may miss a query's second neighbour and so pass matches brute force turns
// down; match_to_model searches every match the index passes again, exhaustively. Checked on a
// generated scene: every indexed match is brute force's (same model row, same distance), and the
// index keeps most of brute force's.
TEST(MatchToModel, IndexedMatchesAreBruteForceMatches) {
  const Fixture& fx = fixture();
  const auto rig = sg::sim::default_rig();
  sg::sim::SceneOptions so;
  so.min_distance = 0.45;
  so.max_distance = 0.55;
  const auto pair = sg::sim::StereoRenderer(rig, fx.tex)
                        .render(sg::sim::generate_scene(rig, *fx.tex, so, 7001), 0, 2);
  cv::Mat grey;
  cv::cvtColor(pair.left, grey, cv::COLOR_BGR2GRAY);
  auto ex = sg::features::make_extractor(fx.model.detector, fx.model.descriptor,
                                         sg::locate::locate_extractor_options());
  const auto f = ex.extract(grey);
  const sg::locate::RecogniseOptions ro;
  const auto brute = sg::locate::match_to_model(fx.model, f, ex.norm(), ro);
  ASSERT_GE(brute.size(), 20u);
  for (const auto& index : {sg::features::make_binary_index_matcher(fx.model.descriptors),
                            sg::features::make_binary_index_matcher(fx.model.descriptors, {0})}) {
    const auto hashed = sg::locate::match_to_model(fx.model, f, ex.norm(), ro, index.get());
    size_t kept = 0;
    for (const auto& h : hashed) {
      const auto b = std::find_if(brute.begin(), brute.end(),
                                  [&](const cv::DMatch& m) { return m.queryIdx == h.queryIdx; });
      ASSERT_NE(b, brute.end()) << "query " << h.queryIdx << " passed only through the index";
      EXPECT_EQ(b->distance, h.distance);
      EXPECT_EQ(b->trainIdx, h.trainIdx);
      ++kept;
    }
    std::printf("indexed: %zu of brute force's %zu matches\n", kept, brute.size());
    EXPECT_GE(kept * 10, brute.size() * 7) << kept << " of " << brute.size();
  }
}

// Generated scenes at 0.45-0.65 m. Checked: no false detection anywhere (with and without the
// workpiece); over the detections the accuracy (position <= 1 mm RMS, orientation
// <= 0.5 deg RMS) and no single one beyond 2 mm or 1 deg; all 8 parts found (the full benchmark,
// BENCHMARKS.md, finds 98 %).
TEST(LocateScenes, GroundTruthOnGeneratedScenes) {
  const Fixture& fx = fixture();
  const auto rig = sg::sim::default_rig();
  const sg::sim::StereoRenderer renderer(rig, fx.tex);
  sg::locate::Locator loc(fx.model, rig);
  int parts = 0, detected = 0;
  double pos_sq = 0, rot_sq = 0;
  int made = 0;
  for (uint64_t seed = 7000; made < 10 && seed < 7040; ++seed) {
    sg::sim::SceneOptions so;
    so.min_distance = 0.45;
    so.max_distance = 0.65;
    const bool empty = made >= 8;
    if (empty) so.workpieces.clear();
    sg::sim::SimScene scene;
    try {
      scene = sg::sim::generate_scene(rig, *fx.tex, so, seed);
    } catch (const std::runtime_error&) {
      continue;  // the generator found no free place for the part with this seed
    }
    ++made;
    const auto pair = renderer.render(scene, 0, 2);
    const auto r = loc.locate(pair.left, pair.right);
    const auto s = sg::sim::score_scene(r, scene);
    EXPECT_EQ(s.false_detections, 0) << "seed " << seed;
    if (!r.found) {
      EXPECT_NE(r.reason, sg::locate::Reason::none);
    }
    for (const auto& e : s.errors) {
      EXPECT_LT(e.position_m, 0.002) << "seed " << seed;
      EXPECT_LT(e.rotation_rad * 180 / CV_PI, 1.0) << "seed " << seed;
      pos_sq += e.position_m * e.position_m;
      rot_sq += e.rotation_rad * e.rotation_rad;
    }
    parts += s.workpieces;
    detected += s.detected;
  }
  EXPECT_EQ(parts, 8);
  EXPECT_GE(detected, 8);
  ASSERT_GT(detected, 0);
  EXPECT_LE(std::sqrt(pos_sq / detected), 0.001);
  EXPECT_LE(std::sqrt(rot_sq / detected) * 180 / CV_PI, 0.5);
}

// Tracking: a search region around the part (raw left pixels) finds it as the whole image does,
// with features from that region only; a region away from it finds nothing.
TEST(LocateScenes, SearchRegionTracksThePart) {
  SceneBench bench;
  sg::sim::SceneOptions so = bench.options(0.6);
  so.min_clutter = so.max_clutter = 0;
  const sg::sim::SimScene scene = sg::sim::generate_scene(bench.rig, *bench.fx.tex, so, 7001);
  const auto pair = bench.renderer.render(scene, 0, 2);
  const auto whole = bench.loc.locate(pair.left, pair.right);
  ASSERT_TRUE(whole.found);
  const cv::Rect b = cv::boundingRect(whole.instances[0].outline_px);
  const cv::Rect around(b.x - 40, b.y - 40, b.width + 80, b.height + 80);
  const auto tracked = bench.loc.locate(pair.left, pair.right, around);
  ASSERT_TRUE(tracked.found);
  EXPECT_LT(tracked.searched.area(), whole.searched.area() / 4);
  EXPECT_LT(tracked.features, whole.features);
  const auto e = sg::sim::score_scene(tracked, scene);
  ASSERT_EQ(e.detected, 1);
  EXPECT_LT(e.errors[0].position_m, 0.002);
  EXPECT_LT(e.errors[0].rotation_rad * 180 / CV_PI, 1.0);
  // The same size of region in the opposite corner of the image.
  const cv::Point centre = (b.tl() + b.br()) / 2;
  const int x = centre.x < pair.left.cols / 2 ? pair.left.cols - around.width - 1 : 0;
  const int y = centre.y < pair.left.rows / 2 ? pair.left.rows - around.height - 1 : 0;
  const auto away =
      bench.loc.locate(pair.left, pair.right, cv::Rect(x, y, around.width, around.height));
  EXPECT_FALSE(away.found);
  EXPECT_NE(away.reason, sg::locate::Reason::none);
}

}  // namespace

// The part moved by `shift` (m, left camera frame) and turned by `turn_deg` about its face's
// normal between two pairs.
sg::sim::SimScene moved(sg::sim::SimScene scene, const cv::Vec3d& shift, double turn_deg) {
  for (sg::sim::SimObject& o : scene.objects) {
    if (!o.workpiece) continue;
    const cv::Affine3d turn(cv::Vec3d(0, 0, turn_deg * CV_PI / 180), cv::Vec3d(0, 0, 0));
    o.T_cam_obj = cv::Affine3d(cv::Matx33d::eye(), shift) * o.T_cam_obj * turn;
  }
  return scene;
}

// Tracking from the last pose (Locator::track): a part that stayed or moved as it does between
// two pairs at camera rate (5 mm, 3 deg) is found by aligning its face from the last pose alone,
// without features, as accurately as over the whole image; one moved 35 mm by searching its face
// over the region first; one that also turned (30 mm, 20 deg) by the features around the last
// pose; one taken away is not found (no pose sticks).
TEST(LocateScenes, TrackFollowsThePartFromItsLastPose) {
  SceneBench bench;
  const sg::sim::SceneOptions so = bench.options(0.75);
  int tracked = 0;
  for (const uint64_t seed : {7002u, 7005u, 7009u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const sg::sim::SimScene scene = sg::sim::generate_scene(bench.rig, *bench.fx.tex, so, seed);
    const auto first = bench.renderer.render(scene, 0, 2);
    const auto whole = bench.loc.locate(first.left, first.right);
    if (!whole.found) continue;  // what the whole image misses is not this test's
    const sg::locate::Instance& last = whole.instances[0];
    const auto e_whole = sg::sim::score_scene(whole, scene);
    ASSERT_EQ(e_whole.detected, 1);
    ++tracked;

    // Still, and moved a little: the face aligned from the last pose, no features.
    for (const auto& [shift, turn] :
         {std::pair{cv::Vec3d(0, 0, 0), 0.0}, std::pair{cv::Vec3d(0.004, -0.002, 0.003), 3.0}}) {
      const sg::sim::SimScene now = moved(scene, shift, turn);
      const auto pair = bench.renderer.render(now, 1, 2);
      const auto r = bench.loc.track(pair.left, pair.right, last);
      ASSERT_TRUE(r.found) << sg::locate::to_string(r.reason);
      EXPECT_EQ(r.instances[0].found_by, "last_pose");
      EXPECT_EQ(r.features, 0);
      const auto e = sg::sim::score_scene(r, now);
      ASSERT_EQ(e.detected, 1);
      EXPECT_EQ(e.false_detections, 0);
      EXPECT_LT(e.errors[0].position_m, std::max(0.0015, 2 * e_whole.errors[0].position_m));
      EXPECT_LT(e.errors[0].rotation_rad * 180 / CV_PI, 1.0);
    }
    // Farther than the alignment reaches from the last pose (35 mm): the face searched for over
    // the region by correlation, then aligned; still no features.
    {
      const sg::sim::SimScene now = moved(scene, cv::Vec3d(-0.035, 0.0, 0.005), 3.0);
      const auto pair = bench.renderer.render(now, 1, 2);
      const auto r = bench.loc.track(pair.left, pair.right, last);
      ASSERT_TRUE(r.found) << sg::locate::to_string(r.reason);
      EXPECT_EQ(r.instances[0].found_by, "last_pose");
      EXPECT_EQ(r.features, 0);
      ASSERT_FALSE(r.rejected.empty());  // the alignment from the last pose itself
      EXPECT_NE(r.rejected[0].find("(last pose)"), std::string::npos) << r.rejected[0];
      const auto e = sg::sim::score_scene(r, now);
      ASSERT_EQ(e.detected, 1);
      EXPECT_LT(e.errors[0].position_m, std::max(0.0015, 2 * e_whole.errors[0].position_m));
      EXPECT_LT(e.errors[0].rotation_rad * 180 / CV_PI, 1.0);
    }
    // Turned as well (30 mm, 20 deg): the face searched for turned (track_search_max_turn_deg),
    // then aligned, still without features; without the turns, the features around the last
    // pose.
    {
      const sg::sim::SimScene now = moved(scene, cv::Vec3d(0.03, 0.01, 0), 20.0);
      const auto pair = bench.renderer.render(now, 1, 2);
      sg::locate::LocateOptions no_turns;
      ASSERT_GE(no_turns.track_search_max_turn_deg, 20.0);  // on by default
      no_turns.track_search_max_turn_deg = 0;
      sg::locate::Locator plain(bench.fx.model, bench.rig, cv::Affine3d::Identity(), no_turns);
      for (const bool turns : {true, false}) {
        SCOPED_TRACE(turns ? "with turns" : "translation only");
        const auto r = (turns ? bench.loc : plain).track(pair.left, pair.right, last);
        ASSERT_TRUE(r.found) << sg::locate::to_string(r.reason);
        if (turns) {
          EXPECT_EQ(r.instances[0].found_by, "last_pose");
          EXPECT_EQ(r.features, 0);
        } else {
          EXPECT_GT(r.features, 0);  // the fallback ran
        }
        const auto e = sg::sim::score_scene(r, now);
        ASSERT_EQ(e.detected, 1);
        EXPECT_LT(e.errors[0].position_m, 0.002);
        EXPECT_LT(e.errors[0].rotation_rad * 180 / CV_PI, 1.0);
      }
    }
    // Taken away: nothing, and the attempt from the last pose is named among the rejected.
    {
      sg::sim::SimScene gone = scene;
      gone.objects.erase(std::remove_if(gone.objects.begin(), gone.objects.end(),
                                        [](const sg::sim::SimObject& o) { return o.workpiece; }),
                         gone.objects.end());
      const auto pair = bench.renderer.render(gone, 1, 2);
      const auto r = bench.loc.track(pair.left, pair.right, last);
      EXPECT_FALSE(r.found);
      ASSERT_FALSE(r.rejected.empty());
      EXPECT_NE(r.rejected[0].find("(last pose)"), std::string::npos) << r.rejected[0];
      // The plane view is the whole image's: not within a tracking region.
      for (const auto& line : r.rejected)
        EXPECT_EQ(line.find("(plane view)"), std::string::npos) << line;
      // It was proposed where the last pose put the face.
      ASSERT_EQ(r.rejected_outlines.size(), r.rejected.size());
      ASSERT_EQ(r.rejected_outlines[0].size(), last.outline_px.size());
      for (size_t i = 0; i < last.outline_px.size(); ++i)
        EXPECT_LT(cv::norm(r.rejected_outlines[0][i] - last.outline_px[i]), 1.0) << "corner " << i;
    }
  }
  EXPECT_GE(tracked, 2);
}

// Two look-alike parts tracked together (Locator::track with both of the last pair's instances):
// each is found again from its own last pose, without features, both when they stayed and when
// both moved a little; with one of them taken away, the other is still found and nothing is
// reported where the removed one was.
TEST(LocateScenes, TrackFollowsTwoPartsAtOnce) {
  SceneBench bench;
  int pairs = 0;
  for (const uint64_t seed : {7002u, 7005u, 7009u, 7013u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const auto two = bench.two_parts(seed);
    if (!two) continue;
    const sg::sim::SimScene& scene = two->scene;
    const sg::locate::LocateResult& whole = two->whole;
    ++pairs;
    for (const double step : {0.0, 0.004}) {
      const sg::sim::SimScene now = moved(scene, cv::Vec3d(step, -step, 0), step > 0 ? 2.0 : 0.0);
      const auto pair = bench.renderer.render(now, 1, 2);
      const auto r = bench.loc.track(pair.left, pair.right, whole.instances);
      const auto e = sg::sim::score_scene(r, now);
      EXPECT_EQ(e.detected, 2) << "step " << step;
      EXPECT_EQ(e.false_detections, 0);
      EXPECT_EQ(r.features, 0);  // both from their last poses
      for (const auto& in : r.instances) EXPECT_EQ(in.found_by, "last_pose");
      for (const auto& err : e.errors) EXPECT_LT(err.position_m, 0.003);
      // The first stays the same part (the daemon grasps the first).
      ASSERT_FALSE(r.instances.empty());
      EXPECT_LT(cv::norm(r.instances[0].T_cam_obj.translation() -
                         whole.instances[0].T_cam_obj.translation()),
                0.01);
    }
    // One taken away: the other is found, and nothing where the first one was.
    sg::sim::SimScene one = scene;
    const auto gone = std::find_if(one.objects.begin(), one.objects.end(),
                                   [](const sg::sim::SimObject& o) { return o.workpiece; });
    one.objects.erase(gone);
    const auto pair = bench.renderer.render(one, 1, 2);
    const auto r = bench.loc.track(pair.left, pair.right, whole.instances);
    const auto e = sg::sim::score_scene(r, one);
    EXPECT_EQ(e.detected, 1);
    EXPECT_EQ(e.false_detections, 0);
  }
  EXPECT_GE(pairs, 3);
}

// Locator::redetect (the daemon's look at the whole image while it tracks): a second part beside
// the tracked one is added, each part given once; a tracked part that the whole image misses
// (here a locator whose keypoint and outline passes find nothing) is kept from its last pose.
TEST(LocateScenes, RedetectAddsNewPartsAndKeepsTrackedOnes) {
  SceneBench bench;
  sg::locate::LocateOptions blind_options;
  blind_options.recognise.min_matches = 1000000;
  blind_options.outline.enabled = false;
  blind_options.plane_view.enabled = false;
  sg::locate::Locator blind(bench.fx.model, bench.rig, cv::Affine3d::Identity(), blind_options);
  int checked = 0;
  for (const uint64_t seed : {7002u, 7005u, 7009u, 7013u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const auto two = bench.two_parts(seed);
    if (!two) continue;
    const sg::sim::SimScene& scene = two->scene;
    const sg::sim::RenderedPair& pair = two->pair;
    const sg::locate::LocateResult& whole = two->whole;
    ++checked;
    const auto more = bench.loc.redetect(pair.left, pair.right, {whole.instances[0]});
    const auto e = sg::sim::score_scene(more, scene);
    EXPECT_EQ(e.detected, 2);
    EXPECT_EQ(e.false_detections, 0);
    ASSERT_EQ(more.instances.size(), 2u);  // the tracked one not twice, and first
    EXPECT_EQ(more.instances[0].found_by, "last_pose");
    EXPECT_LT(cv::norm(more.instances[0].T_cam_obj.translation() -
                       whole.instances[0].T_cam_obj.translation()),
              0.003);
    EXPECT_FALSE(blind.locate(pair.left, pair.right).found);
    const auto kept = blind.redetect(pair.left, pair.right, whole.instances);
    EXPECT_EQ(sg::sim::score_scene(kept, scene).detected, 2);
    for (const auto& in : kept.instances) EXPECT_EQ(in.found_by, "last_pose");
  }
  EXPECT_GE(checked, 3);
}
