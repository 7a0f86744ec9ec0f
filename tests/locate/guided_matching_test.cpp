// Guided matching on real photographs with a known homography (Oxford "graf", Mikolajczyk et al.):
// the model is taught from a crop of image 1, the scene is image 4 (seen about 50 deg off the
// first view) shrunk to a small face. From a homography a few percent off, guided matching must
// find several times the correct matches the ratio test against the whole model finds, nearly
// all of them correct, and next to none from a homography that puts the face elsewhere.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fstream>

#include "features/extractor.hpp"
#include "locate/locate_stages.hpp"
#include "locate/workpiece_model.hpp"
#include "test_data.hpp"

namespace {

using sg::locate::WorkpieceModel;

cv::Matx33d read_h(const std::filesystem::path& p) {
  std::ifstream in(p);
  cv::Matx33d H;
  for (int i = 0; i < 9; ++i) in >> H.val[i];
  return H;
}

struct Counts {
  int total = 0, correct = 0;
};

// Matches whose image keypoint lies within 3 px of its model point through the true homography.
Counts count(const WorkpieceModel& m, const sg::features::Features& f,
             const std::vector<cv::DMatch>& matches, const cv::Matx33d& H_true) {
  Counts c;
  for (const auto& x : matches) {
    const cv::Point3f& q = m.object_points[static_cast<size_t>(x.trainIdx)];
    const cv::Vec3d h = H_true * cv::Vec3d(1000.0 * q.x, 1000.0 * q.y, 1);
    const cv::Point2f p(static_cast<float>(h[0] / h[2]), static_cast<float>(h[1] / h[2]));
    ++c.total;
    if (cv::norm(p - f.keypoints[static_cast<size_t>(x.queryIdx)].pt) < 3) ++c.correct;
  }
  return c;
}

// The homography whose face corners are `H`'s moved by `shift` (x the face's size, alternating).
cv::Matx33d perturbed(const WorkpieceModel& m, const cv::Matx33d& H, double shift) {
  const std::vector<cv::Point2f> q = sg::locate::face_outline(m, H);
  const float s = static_cast<float>(shift * std::sqrt(cv::contourArea(q)));
  std::vector<cv::Point2f> moved{q[0] + cv::Point2f(s, s), q[1] + cv::Point2f(-s, s),
                                 q[2] + cv::Point2f(s, -s), q[3] + cv::Point2f(s, s)};
  std::vector<cv::Point2f> mm;
  for (const auto& c : m.face_corners()) mm.emplace_back(1000.f * c.x, 1000.f * c.y);
  cv::Matx33d out;
  cv::getPerspectiveTransform(mm, moved).convertTo(cv::Mat(3, 3, CV_64F, out.val), CV_64F);
  return out;
}

// Graf image 1's crop taught as the face, image 4 shrunk as the scene, the true homography.
struct GrafScene {
  WorkpieceModel model;
  sg::features::Features f;
  cv::Matx33d H_true;
  double k = 0.45;
};

GrafScene graf_scene() {
  GrafScene g;
  const cv::Mat img1 =
      cv::imread(sg::test::data_path("oxford-affine/graf/img1.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat img4 =
      cv::imread(sg::test::data_path("oxford-affine/graf/img4.png").string(), cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(img1.empty());
  EXPECT_FALSE(img4.empty());
  // The face: a 360 x 240 px crop of image 1 taught as 120 x 80 mm (3 px per mm).
  const cv::Rect crop(220, 200, 360, 240);
  sg::locate::ModelSpec spec;
  spec.face_width = 0.12;
  spec.face_height = 0.08;
  // Views at 35 and 55 deg at the taught scale only: the scene's face (0.45 of it, 50 deg off)
  // lies between the model's views, where the ratio test finds few correct matches and guided
  // matching has to find the rest. (With the default views, which add the face at 0.6 and 0.36,
  // the ratio test alone finds 48 correct of 105 here, guided matching 64 and the refit 74.)
  spec.tilts_deg = {35, 55};
  spec.scales = {1};
  g.model = sg::locate::build_model({{img1, crop, {}}}, spec);
  // The scene: image 4 at 0.45 (the face about 110 px wide, seen some 50 deg off its normal).
  const double k = g.k;
  cv::Mat scene;
  cv::resize(img4, scene, {}, k, k, cv::INTER_AREA);
  // face mm (x right, y up, centre 0) -> image-1 pixels -> image-4 pixels -> scene pixels.
  const cv::Matx33d A(3, 0, crop.x + crop.width / 2.0 - 0.5, 0, -3,
                      crop.y + crop.height / 2.0 - 0.5, 0, 0, 1);
  const cv::Matx33d S(k, 0, 0.5 * k - 0.5, 0, k, 0.5 * k - 0.5, 0, 0, 1);
  g.H_true = S * read_h(sg::test::data_path("oxford-affine/graf/H1to4p")) * A;
  auto extractor = sg::features::make_extractor(g.model.detector, g.model.descriptor,
                                                sg::locate::locate_extractor_options());
  g.f = extractor.extract(scene);
  return g;
}

TEST(GuidedMatching, FindsTheSteepSmallFacesCorrectMatches) {
  SG_REQUIRE_DATA("oxford-affine/graf/img4.png");
  const GrafScene g = graf_scene();
  const WorkpieceModel& model = g.model;
  const sg::features::Features& f = g.f;
  const cv::Matx33d& H_true = g.H_true;
  const double k = g.k;
  ASSERT_GE(model.size(), 200);
  const sg::locate::RecogniseOptions ro;
  const Counts ratio =
      count(model, f, sg::locate::match_to_model(model, f, cv::NORM_HAMMING, ro), H_true);

  const sg::locate::GuidedOptions go;
  const Counts guided = count(
      model, f, sg::locate::guided_matches(model, f, perturbed(model, H_true, 0.06), go), H_true);
  std::printf("ratio test: %d correct of %d; guided (6 %% off): %d correct of %d\n", ratio.correct,
              ratio.total, guided.correct, guided.total);
  // One round from a homography 6 % off: the wide radius also admits near misses.
  EXPECT_GE(guided.correct, 1.5 * ratio.correct);
  EXPECT_GE(guided.correct, 0.5 * guided.total);

  // Both rounds with the refit between them, as recognise() runs them.
  sg::locate::Detection d;
  d.H = perturbed(model, H_true, 0.06);
  sg::locate::refine_by_guided_matching(model, f, ro, d);
  const Counts refined = count(model, f, d.inliers, H_true);
  double corner_err = 0;
  const auto got = sg::locate::face_outline(model, d.H),
             truth = sg::locate::face_outline(model, H_true);
  for (size_t i = 0; i < 4; ++i)
    corner_err = std::max(corner_err, double(cv::norm(got[i] - truth[i])));
  std::printf("refined: %d correct of %d inliers, corners %.2f px off\n", refined.correct,
              refined.total, corner_err);
  EXPECT_GE(refined.correct, 2 * ratio.correct);
  EXPECT_GE(refined.correct, 0.9 * refined.total);
  EXPECT_LT(corner_err, 2.0);

  // The face predicted a face width to the side: whatever matches it finds are few.
  const cv::Matx33d aside = cv::Matx33d(1, 0, 1.2 * 120 * 3 * k, 0, 1, 0, 0, 0, 1) * H_true;
  const Counts wrong = count(model, f, sg::locate::guided_matches(model, f, aside, go), H_true);
  std::printf("guided (face a width aside): %d matches\n", wrong.total);
  EXPECT_LE(wrong.total, guided.correct / 3);
}

// recognise() turns down a face larger than it can appear (LocateOptions' depth range sets
// max_face_px): its outline would use up the matches of every part inside it.
TEST(Recognise, FaceLargerThanItCanAppearIsImplausible) {
  SG_REQUIRE_DATA("oxford-affine/graf/img4.png");
  const GrafScene g = graf_scene();
  sg::locate::RecogniseOptions ro;
  const auto matches = sg::locate::match_to_model(g.model, g.f, cv::NORM_HAMMING, ro);
  const double size_px = std::sqrt(cv::contourArea(sg::locate::face_outline(g.model, g.H_true)));
  const cv::Size image(360, 288);
  sg::locate::Reason why = sg::locate::Reason::none;
  ro.max_face_px = 2 * size_px;
  const auto found = sg::locate::recognise(g.model, g.f, matches, image, ro, &why);
  ASSERT_FALSE(found.empty()) << sg::locate::to_string(why);
  const auto got = sg::locate::face_outline(g.model, found[0].H);
  const auto truth = sg::locate::face_outline(g.model, g.H_true);
  for (size_t i = 0; i < 4; ++i) EXPECT_LT(cv::norm(got[i] - truth[i]), 0.08 * size_px) << i;

  ro.max_face_px = 0.5 * size_px;
  const auto none = sg::locate::recognise(g.model, g.f, matches, image, ro, &why);
  for (const auto& d : none)
    EXPECT_LE(std::sqrt(cv::contourArea(d.outline)), ro.max_face_px + 1e-6);
  EXPECT_TRUE(none.empty() ? why == sg::locate::Reason::implausible_outline ||
                                 why == sg::locate::Reason::too_few_inliers
                           : true);
}

}  // namespace
