// Calibration boards and their detection: a chessboard (inner corners cols x rows) or a ChArUco
// board (squares cols x rows, OpenCV aruco), with sub-pixel corner refinement.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <utility>
#include <vector>

namespace sg::calib {

enum class BoardKind { chessboard, charuco };

struct Board {
  BoardKind kind = BoardKind::chessboard;
  int cols = 9, rows = 6;                  // chessboard: inner corners; charuco: squares
  double square_m = 0.025;                 // square side (m)
  double marker_m = 0.0;                   // charuco marker side (m)
  std::string dictionary = "DICT_4X4_50";  // charuco: a cv::aruco predefined dictionary name

  int corner_count() const {
    return kind == BoardKind::chessboard ? cols * rows : (cols - 1) * (rows - 1);
  }
  // Board-frame 3-D position of corner `id` (z = 0; chessboard ids run row by row).
  cv::Point3f corner(int id) const;
  std::string describe() const;  // "chessboard 9x6 25mm"
};

// "25mm", "2.5cm", "0.025m" -> metres. Throws std::invalid_argument (message names the text).
double parse_length(const std::string& text);
// "9x6" -> {9, 6}. Throws std::invalid_argument.
std::pair<int, int> parse_grid(const std::string& text);

struct DetectOptions {
  int subpix_half_window = 11;  // cornerSubPix winSize (half side), OpenCV's stereo sample uses 11
  bool adapt_window = true;     // shrink the window below half the smallest corner spacing
  int subpix_iterations = 30;
  double subpix_epsilon = 0.01;
  bool fast_check = false;  // CALIB_CB_FAST_CHECK before the full search
};

struct Detection {
  bool found = false;
  std::vector<cv::Point2f> corners;  // image positions (px)
  std::vector<int> ids;              // board corner ids, same order
};

// Detects the board in an 8-bit grey or BGR image. A chessboard is found whole or not at all;
// a ChArUco board may be partial (found when at least 6 corners are seen).
Detection detect_board(const cv::Mat& image, const Board& board, const DetectOptions& options = {});

}  // namespace sg::calib
