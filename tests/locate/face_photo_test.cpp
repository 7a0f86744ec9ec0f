// Models from a photographed face: the part photographed at an angle under a scene's light and
// rectified from its four corners looks like the face seen straight on, the model built from it
// finds the part in that scene, and bad corners are refused with what is wrong.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <memory>
#include <string>

#include "locate/face_rectify.hpp"
#include "locate/locator.hpp"
#include "sim/default_rig.hpp"
#include "sim/locate_score.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"
#include "sim/workpiece_photo.hpp"
#include "sim/workpiece_reference.hpp"

namespace {

// Zero-mean normalised correlation of two grey images of one size.
double ncc(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat r;
  cv::matchTemplate(a, b, r, cv::TM_CCOEFF_NORMED);
  return r.at<float>(0, 0);
}

cv::Mat grey(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  return g;
}

TEST(FacePhoto, RectifiedPhotoMatchesTheFaceSeenStraightOn) {
  const auto rig = sg::sim::default_rig();
  auto tex = std::make_shared<const sg::sim::TextureSet>();
  sg::sim::SceneOptions o;
  o.workpieces = {sg::sim::WorkpieceSpec{sg::sim::Shape::box, {0.09, 0.06, 0.03}, "label"}};
  const sg::sim::SimScene scene = sg::sim::generate_scene(rig, *tex, o, 11);
  const sg::sim::FacePhoto photo = sg::sim::photograph_face(tex, o.workpieces[0], scene, 11);
  EXPECT_GE(photo.tilt_deg, 20.0);
  EXPECT_LE(photo.tilt_deg, 35.0);
  const sg::locate::ReferenceView v =
      sg::locate::rectified_view(photo.image, photo.corners, 0.09, 0.06);
  // The view's px per metre follows the photo (the face about 0.6 of its 640 px width).
  EXPECT_GT(v.image.cols, 300);
  EXPECT_LT(v.image.cols, 450);
  EXPECT_NEAR(v.image.cols * 0.06 / 0.09, v.image.rows, 1.0);
  const double px_per_m = v.image.cols / 0.09;
  const cv::Mat straight =
      grey(sg::sim::render_reference_view(tex, o.workpieces[0], px_per_m).image);
  ASSERT_EQ(straight.size(), v.image.size());
  cv::Mat a, b;
  cv::GaussianBlur(grey(v.image), a, {0, 0}, 1.0);
  cv::GaussianBlur(straight, b, {0, 0}, 1.0);
  const double right_corners = ncc(a, b);
  EXPECT_GT(right_corners, 0.85);
  // Corners one click-width off the face give a worse match: the corners are where they count.
  auto shifted = photo.corners;
  for (auto& c : shifted) c += cv::Point2f(6, 0);
  cv::GaussianBlur(grey(sg::locate::rectified_view(photo.image, shifted, 0.09, 0.06).image), a,
                   {0, 0}, 1.0);
  EXPECT_LT(ncc(a, b), right_corners - 0.1);
}

TEST(FacePhoto, ModelFromThePhotoFindsThePart) {
  const auto rig = sg::sim::default_rig();
  auto tex = std::make_shared<const sg::sim::TextureSet>();
  const sg::sim::StereoRenderer renderer(rig, tex);
  int found = 0;
  for (uint64_t seed : {21u, 22u, 23u}) {
    sg::sim::SceneOptions o;
    o.workpieces = {sg::sim::WorkpieceSpec{sg::sim::Shape::box, {0.10, 0.07, 0.03}, "graffiti"}};
    o.cast_shadows = true;
    o.min_specular = o.max_specular = 0.2;
    const sg::sim::SimScene scene = sg::sim::generate_scene(rig, *tex, o, seed);
    sg::locate::Locator loc(
        sg::sim::build_photo_model(tex, o.workpieces[0], scene,
                                   sg::sim::sim_model_spec(o.workpieces[0]), seed),
        rig);
    const auto pair = renderer.render(scene, 0, 2);
    const auto s = sg::sim::score_scene(loc.locate(pair.left, pair.right), scene);
    EXPECT_EQ(s.false_detections, 0) << seed;
    for (const auto& e : s.errors) {
      EXPECT_LT(e.position_m, 0.003) << seed;
      EXPECT_LT(e.rotation_rad * 180 / CV_PI, 1.5) << seed;
    }
    found += s.detected;
  }
  EXPECT_GE(found, 2);
}

TEST(FacePhoto, BadCornersAreRefusedWithWhatIsWrong) {
  const cv::Mat photo(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  const std::array<cv::Point2f, 4> good{cv::Point2f(100, 100), cv::Point2f(400, 110),
                                        cv::Point2f(390, 300), cv::Point2f(110, 290)};
  EXPECT_EQ(sg::locate::rectified_view(photo, good, 0.09, 0.06).image.cols, 300);
  auto message = [&](const std::array<cv::Point2f, 4>& c, double w) {
    try {
      sg::locate::rectified_view(photo, c, w, 0.06);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::array<cv::Point2f, 4> swapped{good[1], good[0], good[2], good[3]};
  EXPECT_NE(message(swapped, 0.09).find("not a convex quad"), std::string::npos);
  auto outside = good;
  outside[2] = {700, 300};
  EXPECT_NE(message(outside, 0.09).find("outside the 640x480 photo"), std::string::npos);
  EXPECT_NE(message(good, 0).find("must be > 0"), std::string::npos);
  EXPECT_NE(message(good, 0.09).find("no error"), std::string::npos);
  // A cylinder's face has no corners to click.
  sg::sim::WorkpieceSpec cyl{sg::sim::Shape::cylinder, {0.06, 0.06, 0.03}, "label"};
  auto tex = std::make_shared<const sg::sim::TextureSet>();
  EXPECT_THROW(sg::sim::photograph_face(tex, cyl, sg::sim::SimScene{}, 1), std::invalid_argument);
}

}  // namespace
