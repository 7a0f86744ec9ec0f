#include "sim/chessboard_views.hpp"

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <random>
#include <stdexcept>

namespace sg::sim {
namespace {

bool visible(const calib::StereoCalibration& c, const BoardSpec& b, const cv::Affine3d& T) {
  const double s = b.square_m;
  const double w = (b.inner_cols + 2) * s, h = (b.inner_rows + 2) * s;
  std::vector<cv::Point3d> pts;
  for (double x : {-s, w / 2 - s, w - s})
    for (double y : {-s, h / 2 - s, h - s}) pts.emplace_back(T * cv::Vec3d(x, y, 0));
  for (int cam = 0; cam < 2; ++cam) {
    std::vector<cv::Point3d> pc = pts;
    if (cam == 1) {
      const cv::Affine3d Tr(cv::Matx33d(c.R), cv::Vec3d(c.T));
      for (auto& p : pc) p = Tr * cv::Vec3d(p);
    }
    for (const auto& p : pc)
      if (p.z < 0.1) return false;
    std::vector<cv::Point2d> px;
    cv::projectPoints(pc, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cam ? c.K2 : c.K1,
                      cam ? c.D2 : c.D1, px);
    for (const auto& q : px)
      if (q.x < 4 || q.y < 4 || q.x > c.image_size.width - 5 || q.y > c.image_size.height - 5)
        return false;
  }
  return true;
}

}  // namespace

std::vector<BoardView> generate_board_views(const StereoRenderer& renderer, const BoardSpec& board,
                                            int count, uint64_t seed, const BoardViewOptions& opt) {
  std::mt19937_64 g(seed * 2862933555777941757ull + 3037000493ull);
  auto uni = [&](double a, double b) {
    return a + (b - a) * (static_cast<double>(g() >> 11) * (1.0 / 9007199254740992.0));
  };
  const calib::StereoCalibration& c = renderer.calibration();
  const cv::Matx33d Kinv = cv::Matx33d(c.K1).inv();
  const cv::Vec3d centre_b((board.inner_cols + 1) * board.square_m / 2,
                           (board.inner_rows + 1) * board.square_m / 2, 0);
  std::vector<BoardView> views;
  SimScene look;
  look.seed = seed;
  look.noise_sigma = opt.noise_sigma;
  look.blur_sigma = opt.blur_sigma;
  look.light.direction = {0.1, 0.2, 1.0};
  look.light.ambient = 0.55;
  look.light.diffuse = 0.45;
  look.T_cam_table = cv::Affine3d(cv::Matx33d(1, 0, 0, 0, -1, 0, 0, 0, -1), cv::Vec3d(0, 0, 1.5));
  look.table_size = {4, 4};
  int attempts = 0;
  while (static_cast<int>(views.size()) < count) {
    if (++attempts > 5000) throw std::runtime_error("board views: board does not fit the images");
    const double dist = uni(opt.min_distance, opt.max_distance);
    const cv::Vec3d ray = cv::normalize(Kinv * cv::Vec3d(uni(0.1, 0.9) * c.image_size.width,
                                                         uni(0.1, 0.9) * c.image_size.height, 1));
    const double tilt = uni(0, opt.max_tilt_deg) * CV_PI / 180, az = uni(0, 2 * CV_PI);
    const cv::Vec3d axis(std::cos(az), std::sin(az), 0);
    cv::Matx33d Rt, Rr;
    cv::Rodrigues(axis * tilt, Rt);
    cv::Rodrigues(cv::Vec3d(0, 0, uni(-opt.max_roll_deg, opt.max_roll_deg) * CV_PI / 180), Rr);
    const cv::Affine3d T =
        cv::Affine3d(Rt * Rr, ray * dist) * cv::Affine3d(cv::Matx33d::eye(), -centre_b);
    if (!visible(c, board, T)) continue;
    look.light.gain_left = uni(0.9, 1.1);
    look.light.gain_right = look.light.gain_left * uni(0.95, 1.05);
    RenderedPair p = renderer.render_board(board, T, look, views.size(), opt.supersample);
    views.push_back({p.left, p.right, T});
  }
  return views;
}

}  // namespace sg::sim
