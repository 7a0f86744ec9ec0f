#include "generated_hand_eye.hpp"

#include <opencv2/imgcodecs.hpp>

#include <stdexcept>
#include <vector>

#include "calib/board.hpp"
#include "geometry/rotation.hpp"
#include "sim/chessboard_views.hpp"
#include "sim/demo_cell.hpp"

namespace sg::tools {
namespace {

// An image as `handeye --images` reads it: a PNG read as grey. imread's conversion rounds apart
// from cvtColor's, which moves the hand-eye by about 0.05 mm; this way it is the command's.
cv::Mat as_the_command_reads(const cv::Mat& bgr) {
  std::vector<uchar> png;
  cv::imencode(".png", bgr, png);
  return cv::imdecode(png, cv::IMREAD_GRAYSCALE);
}

}  // namespace

cv::Affine3d true_base_cam() {
  return sim::demo_cell().T_base_cam;
}

GeneratedHandEye generated_hand_eye(const sim::StereoRenderer& renderer,
                                    const calib::StereoCalibration& calibration,
                                    const cv::Affine3d& T_base_cam_true, uint64_t seed, int views) {
  sim::BoardSpec board;  // 9 x 6 inner corners, 25 mm: `stereograsp handeye`'s default
  calib::Board b;
  b.cols = board.inner_cols;
  b.rows = board.inner_rows;
  b.square_m = board.square_m;
  // The board 80 mm beyond the flange, a little off its axis and turned: a mount nobody measured.
  const cv::Affine3d T_gripper_board(cv::Vec3d(0.05, -0.08, 0.4), cv::Vec3d(0.012, -0.02, 0.08));
  sim::BoardViewOptions vo;
  vo.min_distance = 0.4;
  vo.max_distance = 0.8;
  // Its own draws: the board views of the calibration come from the same first seed.
  const std::vector<sim::BoardView> shots =
      sim::generate_board_views(renderer, board, views, seed ^ 0x68616e646579ull, vo);
  GeneratedHandEye he;
  std::vector<cv::Mat> grey;
  for (const sim::BoardView& v : shots) {
    he.T_base_gripper.push_back(T_base_cam_true * v.T_cam_board * T_gripper_board.inv());
    he.left.push_back(v.left);
    grey.push_back(as_the_command_reads(v.left));
  }
  try {
    he.result = calib::solve_eye_to_hand(
        he.T_base_gripper, calib::board_poses(grey, b, calibration.K1, calibration.D1));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("generated hand-eye: ") + e.what());
  }
  he.views = static_cast<int>(shots.size());
  he.T_base_cam = he.result.chosen().T_base_cam;
  he.error_position_m = cv::norm(he.T_base_cam.translation() - T_base_cam_true.translation());
  he.error_rotation_rad =
      geometry::rotation_angle_between(T_base_cam_true.rotation(), he.T_base_cam.rotation());
  return he;
}

double hand_eye_error_at(const cv::Affine3d& estimate, const cv::Affine3d& truth, double depth_m) {
  const cv::Vec3d p(0, 0, depth_m);
  return cv::norm(estimate * p - truth * p);
}

}  // namespace sg::tools
