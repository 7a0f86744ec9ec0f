// What a calibration from generated board views costs in 3-D position, against the true rig:
// per calibration (one per board-view seed) the position RMS over the image at 0.4 / 0.8 / 1.2 m,
// and at a face-sized body in the image centre its error against the sigma the calibration's
// parameter covariance gives (stereo::calibration_pose_covariance). See docs/calibration.md.
//   sg-calib-accuracy --seed 7200 --calibrations 12 [--views 20 --board 11x8 --square 0.03
//     --min-distance 0.4 --max-distance 1.0 --max-tilt 45 --fix-k3 --separate-intrinsics --parts]
#include <CLI/CLI.hpp>
#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "calib/calibrate_stereo.hpp"
#include "sim/calibration_error.hpp"
#include "sim/chessboard_views.hpp"
#include "sim/default_rig.hpp"
#include "stereo/calibration_pose_covariance.hpp"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// The error of a 100 x 100 mm body's centre at depth z triangulated with `est` (pixels through
// `truth`), and the centre's sigma from est's parameter covariance (m).
std::pair<double, double> body_error_and_sigma(const sg::calib::StereoCalibration& est,
                                               const sg::calib::StereoCalibration& truth,
                                               double z) {
  const cv::Affine3d T_rl(cv::Matx33d(truth.R), cv::Vec3d(truth.T));
  std::vector<cv::Vec3d> X, Xe;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j) X.emplace_back(0.05 * i, 0.05 * j, z);
  for (const cv::Vec3d& x : X) {
    std::vector<cv::Point3d> a{cv::Point3d(x)}, b{cv::Point3d(T_rl * x)};
    std::vector<cv::Point2d> ul, ur;
    cv::projectPoints(a, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), truth.K1, truth.D1, ul);
    cv::projectPoints(b, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), truth.K2, truth.D2, ur);
    Xe.push_back(sg::stereo::triangulate_raw(est, ul[0], ur[0]));
  }
  const cv::Matx66d C = sg::stereo::calibration_pose_covariance(est, Xe);
  const cv::Matx33d St = sg::stereo::point_covariance(C, Xe[4]);
  return {cv::norm(Xe[4] - X[4]), std::sqrt(St(0, 0) + St(1, 1) + St(2, 2))};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"position error of calibrations from generated board views, against the true rig"};
  int views = 20, calibrations = 4;
  uint64_t seed = 7200;
  std::string grid = "11x8";
  double square = 0.03;
  bool fix_k3 = false, separate = false, parts = false;
  sg::sim::BoardViewOptions vo;
  vo.min_distance = 0.4;
  vo.max_distance = 1.0;
  vo.max_tilt_deg = 45;
  app.add_option("--views", views, "board views per calibration");
  app.add_option("--calibrations", calibrations, "calibrations, one per seed from --seed on");
  app.add_option("--seed", seed, "first board-view seed");
  app.add_option("--board", grid, "inner corners WxH");
  app.add_option("--square", square, "square side (m)");
  app.add_option("--min-distance", vo.min_distance, "camera to board centre (m)");
  app.add_option("--max-distance", vo.max_distance, "camera to board centre (m)");
  app.add_option("--max-tilt", vo.max_tilt_deg, "board normal from the optical axis (deg)");
  app.add_flag("--fix-k3", fix_k3, "CALIB_FIX_K3");
  app.add_flag("--separate-intrinsics", separate, "CALIB_FIX_INTRINSIC in the stereo step");
  app.add_flag("--parts", parts, "the error split by parameter group, per calibration");
  CLI11_PARSE(app, argc, argv);
  sg::sim::BoardSpec board;
  try {
    const auto [cols, rows] = sg::calib::parse_grid(grid);
    board.inner_cols = cols;
    board.inner_rows = rows;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "--board: %s\n", e.what());
    return 2;
  }
  board.square_m = square;
  const sg::calib::StereoCalibration truth = sg::sim::default_rig();
  const sg::sim::StereoRenderer renderer(truth, std::make_shared<const sg::sim::TextureSet>());
  sg::calib::CalibrateOptions o;
  o.board = sg::calib::Board{
      sg::calib::BoardKind::chessboard, board.inner_cols, board.inner_rows, square, 0.0, ""};
  o.drop_outliers = true;
  o.camera_flags = fix_k3 ? cv::CALIB_FIX_K3 : 0;
  o.refine_intrinsics = !separate;
  const std::vector<double> depths{0.4, 0.8, 1.2};
  std::vector<std::vector<double>> rms(3), ratio(3);
  std::printf("%-6s %5s %9s   %-23s   %-35s\n", "seed", "views", "RMS px", "position RMS mm",
              "centre error / sigma mm");
  for (int k = 0; k < calibrations; ++k) {
    const uint64_t s = seed + static_cast<uint64_t>(k);
    std::vector<cv::Mat> l, r;
    for (const auto& v : sg::sim::generate_board_views(renderer, board, views, s, vo)) {
      l.push_back(v.left);
      r.push_back(v.right);
    }
    const sg::calib::CalibrationReport rep = sg::calib::calibrate_stereo(l, r, {}, {}, o);
    const auto p = sg::sim::calibration_error_parts(rep.calib, truth, depths);
    std::printf("%-6llu %5d %9.3f  ", static_cast<unsigned long long>(s), rep.views_used,
                rep.calib.rms_stereo);
    for (int d = 0; d < 3; ++d) {
      rms[size_t(d)].push_back(p.back().error_m[size_t(d)]);
      std::printf(" %7.3f", p.back().error_m[size_t(d)] * 1e3);
    }
    std::printf("  ");
    for (int d = 0; d < 3; ++d) {
      const auto [e, sig] = body_error_and_sigma(rep.calib, truth, depths[size_t(d)]);
      ratio[size_t(d)].push_back(e / sig);
      std::printf(" %5.3f/%5.3f", e * 1e3, sig * 1e3);
    }
    std::printf("\n");
    if (parts)
      for (const auto& q : p)
        std::printf("    %-22s %-36s %7.3f %7.3f %7.3f\n", q.group.c_str(), q.difference.c_str(),
                    q.error_m[0] * 1e3, q.error_m[1] * 1e3, q.error_m[2] * 1e3);
  }
  std::printf("mean position RMS at 0.4 / 0.8 / 1.2 m:");
  for (const auto& v : rms) {
    double m = 0;
    for (double x : v) m += x;
    std::printf(" %.3f", m / std::max<size_t>(1, v.size()) * 1e3);
  }
  std::printf(" mm; median centre error / sigma: %.2f %.2f %.2f\n", median(ratio[0]),
              median(ratio[1]), median(ratio[2]));
  return 0;
}
