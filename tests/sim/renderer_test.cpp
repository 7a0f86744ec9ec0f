// The renderer's geometry is exact: a rendered chessboard's detected corners sit where
// cv::projectPoints (pinhole + OpenCV distortion) puts the board's corners, in both cameras.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>
#include <string>

#include "sim/chessboard_views.hpp"
#include "sim/default_rig.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"
#include "sim/textures.hpp"
#include "test_data.hpp"

namespace sg::sim {

TEST(Renderer, ChessboardCornersLandWhereProjectPointsPutsThem) {
  const calib::StereoCalibration rig = default_rig();
  const StereoRenderer r(rig, std::make_shared<const TextureSet>());
  BoardSpec b;
  BoardViewOptions vo;
  vo.noise_sigma = 0;
  vo.blur_sigma = 0.5;
  vo.max_tilt_deg = 25;
  const auto views = generate_board_views(r, b, 3, 11, vo);
  std::vector<cv::Point3d> obj;
  for (int j = 0; j < b.inner_rows; ++j)
    for (int i = 0; i < b.inner_cols; ++i) obj.push_back(b.corner(i, j));
  cv::Vec3d rv_r;
  cv::Rodrigues(rig.R, rv_r);
  double worst = 0, sum = 0;
  int n = 0;
  for (const auto& v : views) {
    for (int cam = 0; cam < 2; ++cam) {
      cv::Mat grey;
      cv::cvtColor(cam ? v.right : v.left, grey, cv::COLOR_BGR2GRAY);
      std::vector<cv::Point2f> found;
      ASSERT_TRUE(cv::findChessboardCorners(grey, {b.inner_cols, b.inner_rows}, found));
      cv::cornerSubPix(grey, found, {5, 5}, {-1, -1},
                       {cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 1e-4});
      cv::Affine3d T = v.T_cam_board;
      if (cam) T = cv::Affine3d(cv::Matx33d(rig.R), cv::Vec3d(rig.T)) * T;
      cv::Vec3d rv;
      cv::Rodrigues(T.rotation(), rv);
      std::vector<cv::Point2d> proj;
      cv::projectPoints(obj, rv, T.translation(), cam ? rig.K2 : rig.K1, cam ? rig.D2 : rig.D1,
                        proj);
      // Compare each projected corner with the nearest detected one (the detector may number
      // the corners from another end of the board).
      double e = 0;
      for (const auto& q : proj) {
        double best = 1e9;
        for (const auto& f : found) best = std::min(best, cv::norm(cv::Point2d(f) - q));
        e = std::max(e, best);
        sum += best;
        ++n;
      }
      worst = std::max(worst, e);
    }
  }
  std::printf("corner error vs cv::projectPoints: mean %.3f px, worst %.3f px\n", sum / n, worst);
  EXPECT_LT(sum / n, 0.1);  // px, over 3 views x 2 cameras x 54 corners
  EXPECT_LT(worst, 0.4);    // strongly foreshortened corners bias cornerSubPix a little
}

TEST(Renderer, ImagesHaveTheCalibrationSizeAndShowTheScene) {
  const calib::StereoCalibration rig = default_rig();
  auto tex = std::make_shared<const TextureSet>();
  const StereoRenderer r(rig, tex);
  SceneOptions o;
  const SimScene s = generate_scene(rig, *tex, o, 5);
  const RenderedPair p = r.render(s);
  ASSERT_EQ(p.left.size(), rig.image_size);
  ASSERT_EQ(p.right.size(), rig.image_size);
  EXPECT_EQ(p.left.type(), CV_8UC3);
  cv::Scalar mean, sd;
  cv::meanStdDev(p.left, mean, sd);
  EXPECT_GT(sd[0], 20.0);  // textured, not blank
  // The workpiece centre projects inside both images.
  std::vector<cv::Point2d> px;
  cv::projectPoints(std::vector<cv::Point3d>{cv::Point3d(s.objects[0].T_cam_obj.translation())},
                    cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), rig.K1, rig.D1, px);
  EXPECT_TRUE(cv::Rect(0, 0, 640, 480).contains(cv::Point(px[0])));
}

namespace {

// Mean |difference| between the texture at mip level 1 and the 2x2 texel box average of level 0
// taken `shift` texels along u from the same point.
double level1_vs_box(const TextureSet& tex, const std::string& name, double shift) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uv(20.0, 400.0);
  double sum = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double u = uv(rng), v = uv(rng);
    const cv::Vec3f coarse = tex.sample(name, u, v, 2.0);  // exactly level 1
    cv::Vec3f box(0, 0, 0);
    for (double du : {-0.5, 0.5})
      for (double dv : {-0.5, 0.5}) box += tex.sample(name, u + shift + du, v + dv, 1.0) * 0.25f;
    sum += cv::norm(coarse - box, cv::NORM_L1);
  }
  return sum / n;
}

}  // namespace

// A coarse mip level shows the texture where the fine one does: no offset fits it better than
// zero (sampled half a texel off, a far part's texture sat beside its geometry).
TEST(Textures, CoarseMipLevelsStayOnTheFineOnes) {
  const TextureSet tex;
  for (const std::string& name : tex.names()) {
    const double at0 = level1_vs_box(tex, name, 0.0);
    for (double s : {-1.0, -0.5, 0.5, 1.0}) EXPECT_LT(at0, level1_vs_box(tex, name, s)) << name;
  }
}

// A scene naming a texture the set does not have is refused before any pixel is drawn, with the
// name, the folder and the names it has (it used to be drawn silently with another texture).
TEST(Textures, UnknownTextureNameIsAnErrorThatNamesItAndTheFolder) {
  const calib::StereoCalibration rig = default_rig();
  auto tex = std::make_shared<const TextureSet>();
  const StereoRenderer r(rig, tex);
  SimScene s = generate_scene(rig, *tex, SceneOptions{}, 5);
  s.objects[0].texture = "no_such_texture";
  try {
    r.render(s);
    FAIL() << "rendered a scene with an unknown texture";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no_such_texture"), std::string::npos) << m;
    EXPECT_NE(m.find(tex->folder()), std::string::npos) << m;
    EXPECT_NE(m.find("baboon"), std::string::npos) << m;
  }
  s.objects[0].texture = "baboon";
  s.table_texture = "wood_typo";
  EXPECT_THROW(r.render(s), std::invalid_argument);
}

// The face textures a real cell sees: photographs, a printed label with text and low-contrast
// wood and cardboard; every file small (the install carries them all).
TEST(Textures, SetHoldsPhotosPrintAndLowContrastSurfaces) {
  namespace fs = std::filesystem;
  const TextureSet tex(sg::test::source_path("tools/assets/textures").string());
  EXPECT_GE(tex.names().size(), 8u);
  auto grey_std = [&](const std::string& name) {
    cv::Mat g;
    cv::cvtColor(tex.levels(name)[0], g, cv::COLOR_BGR2GRAY);
    cv::Scalar mean, sd;
    cv::meanStdDev(g, mean, sd);
    return sd[0] * 255;
  };
  for (const std::string n : {"wood", "cardboard"}) {
    EXPECT_GT(grey_std(n), 2.0) << n;   // some structure,
    EXPECT_LT(grey_std(n), 15.0) << n;  // but low contrast
  }
  EXPECT_GT(grey_std("label"), 40.0);  // black print on white
  for (const std::string n : {"box", "graffiti"}) EXPECT_TRUE(tex.has(n)) << n;
  for (const auto& e : fs::directory_iterator(tex.folder()))
    EXPECT_LT(fs::file_size(e.path()), 100u * 1024u) << e.path();
}

// The program finds its textures relative to itself (share/stereograsp/textures beside bin/), as
// an installed one does, not through a source path compiled in.
TEST(Textures, DefaultFolderIsBesideTheProgram) {
  if (const char* e = std::getenv("SG_TEXTURE_DIR"); e && *e) GTEST_SKIP() << "SG_TEXTURE_DIR set";
  namespace fs = std::filesystem;
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  EXPECT_EQ(fs::path(default_texture_dir()),
            exe.parent_path().parent_path() / "share/stereograsp/textures");
  EXPECT_GE(TextureSet().names().size(), 8u);
}

}  // namespace sg::sim
