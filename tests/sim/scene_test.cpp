#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sim/default_rig.hpp"
#include "sim/ray_cast.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"
#include "sim/sim_stereo_source.hpp"

namespace sg::sim {

TEST(SceneGenerator, IsDeterministicFromTheSeedAndMeetsTheRanges) {
  const auto rig = default_rig();
  const TextureSet tex;
  SceneOptions o;
  o.random_workpieces = 2;
  for (uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    const SimScene a = generate_scene(rig, tex, o, seed);
    const SimScene b = generate_scene(rig, tex, o, seed);
    ASSERT_EQ(a.objects.size(), b.objects.size());
    int work = 0;
    for (size_t i = 0; i < a.objects.size(); ++i) {
      EXPECT_EQ(
          cv::norm(cv::Mat(a.objects[i].T_cam_obj.matrix), cv::Mat(b.objects[i].T_cam_obj.matrix)),
          0.0);
      const double d = cv::norm(a.objects[i].T_cam_obj.translation());
      EXPECT_GE(d, 0.4);
      EXPECT_LE(d, 0.9);
      if (a.objects[i].workpiece) ++work;
      if (i > 0) {  // random objects: sizes in 30-120 mm
        for (int k = 0; k < 3; ++k) {
          EXPECT_GE(a.objects[i].size[k], 0.03 - 1e-12);
          EXPECT_LE(a.objects[i].size[k], 0.12 + 1e-12);
        }
      }
      // Objects stand on the table: the bottom face centre lies in the table plane.
      const cv::Vec3d bottom =
          a.objects[i].T_cam_obj * cv::Vec3d(0, 0, -0.5 * a.objects[i].size[2]);
      EXPECT_NEAR((a.T_cam_table.inv() * bottom)[2], 0.0, 1e-9);
    }
    EXPECT_EQ(work, 3);
  }
  const SimScene c = generate_scene(rig, tex, o, 1), d = generate_scene(rig, tex, o, 2);
  EXPECT_GT(cv::norm(c.objects[0].T_cam_obj.translation() - d.objects[0].T_cam_obj.translation()),
            1e-3);
}

// The table, background and clutter of a scene come from the six photographs the set first had
// unless asked otherwise, so adding textures leaves the scenes of a seed as they were; with an
// empty list they come from every texture, the newer ones included.
TEST(SceneGenerator, SurfaceTexturesDefaultToTheFirstSixPhotos) {
  const auto rig = default_rig();
  const TextureSet tex;
  const std::vector<std::string> six{"baboon", "building", "butterfly",
                                     "fruits", "home",     "starry_night"};
  auto in_six = [&](const std::string& n) {
    return std::find(six.begin(), six.end(), n) != six.end();
  };
  SceneOptions all;
  all.surface_textures.clear();
  int newer = 0;
  for (uint64_t seed = 1; seed <= 24; ++seed) {
    const SimScene a = generate_scene(rig, tex, SceneOptions{}, seed);
    EXPECT_TRUE(in_six(a.table_texture)) << seed << " " << a.table_texture;
    EXPECT_TRUE(in_six(a.background_texture)) << seed << " " << a.background_texture;
    for (const auto& o : a.objects) EXPECT_TRUE(in_six(o.texture)) << seed << " " << o.texture;
    const SimScene b = generate_scene(rig, tex, all, seed);
    newer += !in_six(b.table_texture);
    for (const auto& o : b.objects) newer += !in_six(o.texture);
  }
  EXPECT_GT(newer, 0);
  SceneOptions typo;
  typo.surface_textures = {"wood_typo"};
  EXPECT_THROW(generate_scene(rig, tex, typo, 1), std::invalid_argument);
}

TEST(SceneGenerator, RenderingIsDeterministic) {
  const auto rig = default_rig();
  auto tex = std::make_shared<const TextureSet>();
  const StereoRenderer r(rig, tex);
  const SimScene s = generate_scene(rig, *tex, SceneOptions{}, 9);
  const RenderedPair a = r.render(s, 0), b = r.render(s, 0), c = r.render(s, 1);
  EXPECT_EQ(cv::norm(a.left, b.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.right, b.right, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.left, c.left, cv::NORM_INF), 0.0);  // new frame, new noise
}

TEST(RayCast, HitsTheWorkpieceAtItsCentreRay) {
  const auto rig = default_rig();
  const TextureSet tex;
  const SimScene s = generate_scene(rig, tex, SceneOptions{}, 3);
  const SimObject& w = s.objects[0];
  const cv::Vec3d top = w.T_cam_obj * cv::Vec3d(0, 0, 0.5 * w.size[2]);  // top face centre
  const RayHit h = cast_ray(s, {0, 0, 0}, top);
  EXPECT_EQ(h.object, 0);
  EXPECT_NEAR(cv::norm(cv::Vec3d(h.point.x, h.point.y, h.point.z) - top), 0.0, 1e-9);
  const RayHit up = cast_ray(s, {0, 0, 0}, {0, -1, -0.2});  // away from the table
  EXPECT_EQ(up.object, RayHit::kNothing);
}

TEST(GroundTruth, RoundTripsThroughYaml) {
  const auto rig = default_rig();
  const TextureSet tex;
  SceneOptions o;
  o.cast_shadows = true;
  o.min_specular = 0.1;
  o.max_specular = 0.4;
  const SimScene s = generate_scene(rig, tex, o, 4);
  const auto path = (std::filesystem::temp_directory_path() / "sg_sim_truth_test.yaml").string();
  save_ground_truth(path, s, rig);
  const SimScene t = load_ground_truth(path);
  const auto c = calib::load_stereo_calibration(path);
  ASSERT_EQ(t.objects.size(), s.objects.size());
  for (size_t i = 0; i < s.objects.size(); ++i) {
    EXPECT_EQ(t.objects[i].name, s.objects[i].name);
    EXPECT_EQ(t.objects[i].shape, s.objects[i].shape);
    EXPECT_LT(
        cv::norm(cv::Mat(t.objects[i].T_cam_obj.matrix), cv::Mat(s.objects[i].T_cam_obj.matrix)),
        1e-12);
  }
  EXPECT_TRUE(t.light.shadows);
  EXPECT_GE(s.light.specular, 0.1);
  EXPECT_DOUBLE_EQ(t.light.specular, s.light.specular);
  EXPECT_DOUBLE_EQ(t.light.shininess, s.light.shininess);
  EXPECT_LT(cv::norm(c.K1, rig.K1), 1e-12);
  EXPECT_LT(cv::norm(c.T, rig.T), 1e-15);
  std::filesystem::remove(path);
}

TEST(SimStereoSource, DeliversNumberedTimestampedFramesThenHangs) {
  const calib::StereoCalibration rig = default_rig();
  auto textures = std::make_shared<const TextureSet>();
  SimSourceOptions o;
  o.max_frames = 3;
  SimStereoSource src(rig, textures, generate_scene(rig, *textures, {}, 2), o);
  EXPECT_NE(src.describe().find("sim seed=2"), std::string::npos);
  int64_t last_ns = 0;
  cv::Mat first_left;
  for (uint64_t i = 0; i < 3; ++i) {
    const auto f = src.next(std::chrono::milliseconds(100));
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(f->index, i);
    EXPECT_GT(f->t_left_ns, last_ns);
    EXPECT_EQ(f->t_left_ns, f->t_right_ns);
    last_ns = f->t_left_ns;
    EXPECT_EQ(f->left.size(), cv::Size(640, 480));
    if (i == 0)
      first_left = f->left;
    else
      EXPECT_GT(cv::norm(f->left, first_left, cv::NORM_L1), 0.0) << "new sensor noise per frame";
  }
  // A camera that has hung: the caller's timeout is waited out, then nothing.
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(src.next(std::chrono::milliseconds(100)).has_value());
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(100));
  EXPECT_TRUE(src.scene().objects[0].workpiece);
}

}  // namespace sg::sim
