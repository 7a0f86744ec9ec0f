// The renderer's shadows and highlight: a box blocks the light where its shadow falls on the
// table (ambient only there, lit table unchanged elsewhere), and a specular highlight brightens
// the box's face where it mirrors the light, not the table. Both are off unless asked for.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "sim/default_rig.hpp"
#include "sim/ray_cast.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"

namespace sg::sim {
namespace {

// One tall box (40 x 40 x 80 mm) on the table, no clutter, no noise or blur, gains 1.
SimScene lone_box(const calib::StereoCalibration& rig, const TextureSet& tex) {
  SceneOptions o;
  o.workpieces = {WorkpieceSpec{Shape::box, {0.04, 0.04, 0.08}, "fruits"}};
  o.min_clutter = o.max_clutter = 0;
  o.noise_sigma = o.blur_sigma = 0;
  o.vary_lighting = false;
  SimScene s = generate_scene(rig, tex, o, 3);
  s.light.gain_left = s.light.gain_right = 1.0;
  return s;
}

// Grey level of the left image at the projection of camera-frame point p.
double grey_at(const cv::Mat& bgr, const calib::StereoCalibration& rig, const cv::Vec3d& p) {
  std::vector<cv::Point2d> px;
  cv::projectPoints(std::vector<cv::Point3d>{{p[0], p[1], p[2]}}, cv::Vec3d(0, 0, 0),
                    cv::Vec3d(0, 0, 0), rig.K1, rig.D1, px);
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  const cv::Rect r(cvRound(px[0].x) - 1, cvRound(px[0].y) - 1, 3, 3);
  return cv::mean(g(r & cv::Rect({}, g.size())))[0];
}

// Where the ray from the box's centre along the light meets the table (camera frame).
cv::Vec3d shadow_point(const SimScene& s, const cv::Vec3d& light) {
  const cv::Vec3d c = s.objects[0].T_cam_obj.translation();
  const cv::Vec3d n = s.T_cam_table.rotation() * cv::Vec3d(0, 0, 1);
  const double t = (s.T_cam_table.translation() - c).dot(n) / light.dot(n);
  return c + t * light;
}

}  // namespace

TEST(Lighting, ObjectsShadowTheTableOnlyWhereTheyBlockTheLight) {
  const auto rig = default_rig();
  auto tex = std::make_shared<const TextureSet>();
  const StereoRenderer r(rig, tex);
  SimScene s = lone_box(rig, *tex);
  const cv::Matx33d R = s.T_cam_table.rotation();
  const cv::Vec3d up(R(0, 2), R(1, 2), R(2, 2)), side(R(0, 0), R(1, 0), R(2, 0));
  s.light.direction = cv::normalize(-up + 2.5 * side);  // low, from one side
  const cv::Vec3d in_shade = shadow_point(s, s.light.direction);
  const cv::Vec3d c = s.objects[0].T_cam_obj.translation();
  const cv::Vec3d lit_side = in_shade - 2.0 * (in_shade - c).dot(side) * side;  // mirrored
  // Both points are table seen by the camera, not the box.
  for (const cv::Vec3d& p : {in_shade, lit_side}) {
    const RayHit h = cast_ray(s, {0, 0, 0}, p);
    ASSERT_EQ(h.object, RayHit::kTable);
    ASSERT_LT(cv::norm(cv::Vec3d(h.point) - p), 1e-6);
  }
  const RenderedPair off = r.render(s);
  s.light.shadows = true;
  const RenderedPair on = r.render(s);
  const double cosi = std::max(0.0, -up.dot(s.light.direction));
  const double expected = s.light.ambient / (s.light.ambient + s.light.diffuse * cosi);
  const double ratio = grey_at(on.left, rig, in_shade) / grey_at(off.left, rig, in_shade);
  EXPECT_LT(ratio, 0.9);
  EXPECT_NEAR(ratio, expected, 0.05);
  EXPECT_NEAR(grey_at(on.left, rig, lit_side), grey_at(off.left, rig, lit_side), 0.5);
}

TEST(Lighting, HighlightBrightensTheFaceWhereItMirrorsTheLight) {
  const auto rig = default_rig();
  auto tex = std::make_shared<const TextureSet>();
  const StereoRenderer r(rig, tex);
  SimScene s = lone_box(rig, *tex);
  s.light.ambient = s.light.diffuse = 0.3;
  // The light mirrored by the top face into the left camera at the face's centre.
  const cv::Vec3d top = s.objects[0].T_cam_obj * cv::Vec3d(0, 0, 0.04);
  const cv::Vec3d n = s.T_cam_table.rotation() * cv::Vec3d(0, 0, 1);
  const cv::Vec3d to_eye = cv::normalize(-top);
  s.light.direction = -(2 * n.dot(to_eye) * n - to_eye);
  const cv::Vec3d table_pt = s.T_cam_table.translation();
  ASSERT_EQ(cast_ray(s, {0, 0, 0}, table_pt).object, RayHit::kTable);
  const RenderedPair matte = r.render(s);
  s.light.specular = 0.3;
  s.light.shininess = 50;
  const RenderedPair shiny = r.render(s);
  const double gain = grey_at(shiny.left, rig, top) - grey_at(matte.left, rig, top);
  EXPECT_GT(gain, 0.25 * 255);
  EXPECT_LT(gain, 0.3 * 255 + 2);
  EXPECT_NEAR(grey_at(shiny.left, rig, table_pt), grey_at(matte.left, rig, table_pt), 0.5);
  // Off by default: a generated scene has neither.
  EXPECT_FALSE(generate_scene(rig, *tex, SceneOptions{}, 3).light.shadows);
  EXPECT_EQ(generate_scene(rig, *tex, SceneOptions{}, 3).light.specular, 0.0);
}

}  // namespace sg::sim
