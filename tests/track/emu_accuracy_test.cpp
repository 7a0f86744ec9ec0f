// The tracker on station-emu's own frames, against the emulator's ground truth: the taught
// point (the centre of the crop) is found where it projects, at every place along the rail.
// With the telescope on the face's centre the target sits ~10 px below the image centre (the
// camera's parallax), and the taught crop's centre lies ~0.24 px above the face's centre; that
// offset must stay what it was when the target was taught, as the target moves along the rail,
// turns to the instrument, changes its scale by 3 % and its shading with the fixed sun.
// Features alone (SURF keypoints, affine least squares) held it to 0.05-0.08 px in V between
// places (4 frames each: -0.25 px taught, -0.33, -0.25, -0.32 at y = -1, 0, +1 m), 0.2-0.3 mm
// in Z at 10 m; refined by intensity (ECC of the taught patch) it holds to 0.01 px.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "emu_config.hpp"
#include "emu_renderer.hpp"
#include "emu_scene.hpp"
#include "overview_camera.hpp"
#include "station/polar.hpp"
#include "track/pixel_angles.hpp"
#include "track/tracker.hpp"

namespace {

namespace se = sg::station_emu;

Eigen::Vector3d face_centre(const se::EmuScene& scene, double t) {
  const cv::Vec3d c = scene.target_position(t);
  const Eigen::Vector3d h(c[0], c[1], 0);
  return Eigen::Vector3d(c[0], c[1], c[2]) - 0.01 * h.normalized();  // half the box's depth
}

}  // namespace

TEST(EmuAccuracy, TaughtPointIsFoundWhereItProjectsAlongTheRail) {
  se::EmuConfig cfg;  // the default target, still at y = -2, -1, 0, +1 m in turn
  cfg.script.keys = {{0, 0}, {10, 0}, {11, 1}, {20, 1}, {21, 2}, {30, 2}, {31, 3}, {40, 3}};
  const se::EmuScene scene(cfg);
  const se::OverviewCamera camera(scene);
  const sg::track::ExactCameraModel truth = sg::track::camera_from_fov(
      {cfg.camera.width, cfg.camera.height}, cfg.camera.fov_h_deg * std::numbers::pi / 180,
      cfg.camera.fov_v_deg * std::numbers::pi / 180, cfg.camera.offset);
  // The telescope on the face's centre at t; the offset of the tracked point from it (px).
  sg::track::Tracker tracker(sg::track::teach(
      [&] {
        const auto p = sg::station::local_to_polar(face_centre(scene, 5));
        return camera.render(5, p.hz, p.v, 0);
      }(),
      cv::Rect(268, 198, 104, 104)));
  auto offset = [&](double t) {
    const auto p = sg::station::local_to_polar(face_centre(scene, t));
    const auto px = sg::track::exact_pixel(truth, p.hz, p.v, face_centre(scene, t));
    cv::Point2d sum(0, 0);
    const int n = 4;
    for (int k = 0; k < n; ++k) {
      tracker.reset();
      const auto r = tracker.step(camera.render(t, p.hz, p.v, uint64_t(1 + k + 10 * t)), t);
      EXPECT_TRUE(r.found) << "t " << t;
      sum += cv::Point2d(r.centre.x - px->x, r.centre.y - px->y) / n;
    }
    return sum;
  };
  const cv::Point2d taught = offset(5);
  EXPECT_NEAR(taught.y, -0.24, 0.03);  // 249.5 (crop centre) against 239.5 + fy 0.045 / s
  EXPECT_NEAR(taught.x, 0.0, 0.03);
  for (const double t : {15.0, 25.0, 35.0}) {
    const cv::Point2d o = offset(t);
    EXPECT_NEAR(o.x, taught.x, 0.03) << "y " << scene.target_position(t)[1];
    EXPECT_NEAR(o.y, taught.y, 0.02) << "y " << scene.target_position(t)[1];
  }
}
