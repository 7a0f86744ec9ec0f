// The reported sigma carries the calibration's uncertainty: a calibration whose parameters are
// off (focal lengths and the right principal point, as a calibration from few board views is)
// and which says so in its parameter covariance gives a larger sigma than the same calibration
// without one, and the pose error it causes stays within a few of those sigmas.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "calib/calibration_parameters.hpp"
#include "locate/locator.hpp"
#include "sim/default_rig.hpp"
#include "sim/locate_score.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"
#include "sim/workpiece_reference.hpp"

namespace {

// The rig with fx, fy of both cameras moved by +`df` px and the right cx by +`dcx` px, and a
// parameter covariance of exactly those 1-sigma values (or none).
sg::calib::StereoCalibration perturbed_rig(double df, double dcx, bool with_covariance) {
  const sg::calib::StereoCalibration rig = sg::sim::default_rig();
  const std::vector<std::string> names = sg::calib::parameter_names(rig);
  cv::Mat p = sg::calib::calibration_parameters(rig);
  const int n = p.rows;
  cv::Mat cov = cv::Mat::zeros(n, n, CV_64F);
  for (int i = 0; i < n; ++i) {
    const std::string& k = names[static_cast<size_t>(i)];
    const double d = k == "cx2" ? dcx : (k[0] == 'f' ? df : 0.0);
    p.at<double>(i) += d;
    cov.at<double>(i, i) = d * d;
  }
  sg::calib::StereoCalibration c = sg::calib::with_parameters(rig, p);
  c = sg::calib::make_stereo_calibration(c.image_size, c.K1, c.D1, c.K2, c.D2, c.R, c.T);
  if (with_covariance) c.parameter_covariance = cov;
  return c;
}

TEST(CalibrationSigma, GrowsWithTheCalibrationsUncertaintyAndCoversItsError) {
  auto tex = std::make_shared<const sg::sim::TextureSet>();
  const sg::sim::WorkpieceSpec part;
  const sg::locate::WorkpieceModel model =
      sg::sim::build_sim_model(tex, part, sg::sim::sim_model_spec(part));
  const sg::calib::StereoCalibration truth = sg::sim::default_rig();
  const sg::sim::StereoRenderer renderer(truth, tex);
  sg::sim::SceneOptions so;
  so.min_distance = 0.7;
  so.max_distance = 0.8;
  so.min_clutter = so.max_clutter = 0;
  const sg::sim::SimScene scene = sg::sim::generate_scene(truth, *tex, so, 7001);
  const auto pair = renderer.render(scene, 0, 2);

  // 1 px on the focal lengths, 0.3 px on the right principal point (a disparity offset: about
  // 4.5 mm of depth at 0.75 m).
  // Its sigma is beyond what locate gives a grasp by default (uncertain_pose): that limit is
  // lifted.
  // Guided matching is off: with its extra keypoints near the face's edges this perturbed rig's
  // stereo points lie 4.1-4.2 mm RMS off their plane (not_planar, limit 4 mm), and with that
  // limit lifted the pose kept is another one (0.8 mm off); the sigma is what is tested here.
  sg::locate::LocateOptions o;
  o.max_sigma_position = 0.1;
  o.recognise.guided.enabled = false;
  sg::locate::Locator plain(model, perturbed_rig(1.0, 0.3, false), cv::Affine3d::Identity(), o);
  sg::locate::Locator honest(model, perturbed_rig(1.0, 0.3, true), cv::Affine3d::Identity(), o);
  const auto a = plain.locate(pair.left, pair.right);
  const auto b = honest.locate(pair.left, pair.right);
  auto why = [](const sg::locate::LocateResult& r) {
    std::string s = sg::locate::to_string(r.reason);
    for (const auto& line : r.rejected) s += "\n  " + line;
    return s;
  };
  ASSERT_TRUE(a.found) << why(a);
  ASSERT_TRUE(b.found) << why(b);
  const double sa = cv::norm(a.instances[0].sigma_position);
  const double sb = cv::norm(b.instances[0].sigma_position);
  EXPECT_GT(sb, 2 * sa) << "sigma " << sa * 1e3 << " mm -> " << sb * 1e3 << " mm";
  EXPECT_GE(cv::norm(b.instances[0].sigma_rotation), cv::norm(a.instances[0].sigma_rotation));

  // The same pose either way; its error is mostly the calibration's, beyond the plain sigma and
  // within three of the honest one.
  const auto ea = sg::sim::score_scene(a, scene), eb = sg::sim::score_scene(b, scene);
  ASSERT_EQ(eb.detected, 1);
  ASSERT_EQ(ea.detected, 1);
  EXPECT_NEAR(ea.errors[0].position_m, eb.errors[0].position_m, 1e-9);
  EXPECT_GT(eb.errors[0].position_m, 2 * sa);
  EXPECT_LT(eb.errors[0].position_m, 3 * sb);
}

}  // namespace
