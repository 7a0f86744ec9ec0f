// Calibration views of a chessboard rendered with a known rig: the test bed for calibration.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/renderer.hpp"

namespace sg::sim {

struct BoardView {
  cv::Mat left, right;       // 8-bit BGR
  cv::Affine3d T_cam_board;  // board pose in the left camera frame
};

struct BoardViewOptions {
  double min_distance = 0.35, max_distance = 0.7;  // camera to board centre (m)
  double max_tilt_deg = 40;                        // board normal away from the optical axis
  double max_roll_deg = 25;  // in-plane rotation (beyond 90 deg a board looks turned over)
  double noise_sigma = 1.0, blur_sigma = 0.6;
  int supersample = 3;
};

// `count` views, each with the whole board (and its margin) inside both images.
std::vector<BoardView> generate_board_views(const StereoRenderer& renderer, const BoardSpec& board,
                                            int count, uint64_t seed,
                                            const BoardViewOptions& options = {});

}  // namespace sg::sim
