// The hand-eye of the accuracy benchmark, found as a user finds it: the arm carries a 9 x 6,
// 25 mm chessboard (`stereograsp handeye`'s default board) on a fixed mount and moves it through
// `views` poses in front of the cameras; the left camera's images are rendered by the simulator,
// taken as grey the way the command reads its PNG files, and go through `stereograsp handeye`'s
// code (calib::board_poses with the locators' calibration, then calib::solve_eye_to_hand): the
// command given these views and poses writes the same T_base_cam.
//
//   const auto he = sg::tools::generated_hand_eye(renderer, calibration, truth, seed);
//   sg::locate::Locator loc(model, calibration, he.T_base_cam);
//
// The arm poses are those that put the board where generate_board_views draws it (0.4-0.8 m from
// the camera, tilted up to 40 deg, turned up to 25 deg in its plane), reported exactly: the
// hand-eye's error is the vision side's (corner detection, the calibration's intrinsics).
#pragma once

#include <opencv2/core/affine.hpp>

#include <cstdint>
#include <vector>

#include "calib/handeye.hpp"
#include "calib/stereo_calibration.hpp"
#include "sim/renderer.hpp"

namespace sg::tools {

struct GeneratedHandEye {
  cv::Affine3d T_base_cam;        // the solver's estimate (result.chosen())
  calib::HandEyeResult result;    // every method's solution and residual
  int views = 0;                  // arm poses used
  double error_position_m = 0;    // |estimate - truth| of the camera's origin
  double error_rotation_rad = 0;  // angle between the estimated and the true rotation
  // The views it was solved from, what `stereograsp handeye --poses --images` reads: the arm
  // poses and the left camera's 8-bit BGR image of the board at each.
  std::vector<cv::Affine3d> T_base_gripper;
  std::vector<cv::Mat> left;
};

// The true cell: the simulated demo cell's camera (sim/demo_cell.hpp), about 0.6 m from the work
// area, looking down at it.
cv::Affine3d true_base_cam();

// Renders with `renderer` (the true rig), finds the board poses with `calibration`'s left
// intrinsics. Deterministic in `seed`. Throws std::runtime_error when the hand-eye fails.
GeneratedHandEye generated_hand_eye(const sim::StereoRenderer& renderer,
                                    const calib::StereoCalibration& calibration,
                                    const cv::Affine3d& T_base_cam_true, uint64_t seed,
                                    int views = 15);

// Where the estimate maps the point `depth_m` ahead of the camera on its optical axis, against
// where the truth does (m): the hand-eye's share of a base-frame error at that depth.
double hand_eye_error_at(const cv::Affine3d& estimate, const cv::Affine3d& truth, double depth_m);

}  // namespace sg::tools
