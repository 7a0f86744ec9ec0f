#include "calib/board.hpp"

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <map>
#include <stdexcept>

namespace sg::calib {

cv::Point3f Board::corner(int id) const {
  if (kind == BoardKind::chessboard)
    return {static_cast<float>((id % cols) * square_m), static_cast<float>((id / cols) * square_m),
            0.f};
  const int n = cols - 1;  // charuco inner corners per row
  return {static_cast<float>((id % n + 1) * square_m), static_cast<float>((id / n + 1) * square_m),
          0.f};
}

std::string Board::describe() const {
  char buf[128];
  if (kind == BoardKind::chessboard)
    std::snprintf(buf, sizeof buf, "chessboard %dx%d %gmm", cols, rows, square_m * 1000);
  else
    std::snprintf(buf, sizeof buf, "charuco %dx%d %gmm marker %gmm %s", cols, rows, square_m * 1000,
                  marker_m * 1000, dictionary.c_str());
  return buf;
}

double parse_length(const std::string& text) {
  size_t pos = 0;
  double v = 0;
  try {
    v = std::stod(text, &pos);
  } catch (const std::exception&) {
    throw std::invalid_argument("length '" + text + "': not a number with a unit (e.g. 25mm)");
  }
  const std::string unit = text.substr(pos);
  double scale = 0;
  if (unit == "mm")
    scale = 1e-3;
  else if (unit == "cm")
    scale = 1e-2;
  else if (unit == "m")
    scale = 1.0;
  else
    throw std::invalid_argument("length '" + text + "': unit must be mm, cm or m");
  if (!(v > 0)) throw std::invalid_argument("length '" + text + "': must be positive");
  return v * scale;
}

std::pair<int, int> parse_grid(const std::string& text) {
  int a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &a, &x, &b, &extra) != 3 || (x != 'x' && x != 'X') ||
      a < 2 || b < 2)
    throw std::invalid_argument("grid '" + text + "': expected WxH with W, H >= 2 (e.g. 9x6)");
  return {a, b};
}

namespace {

cv::aruco::PREDEFINED_DICTIONARY_NAME dictionary_id(const std::string& name) {
  static const std::map<std::string, cv::aruco::PREDEFINED_DICTIONARY_NAME> m = {
      {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
      {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
      {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
      {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
      {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
      {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
      {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
      {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
      {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL}};
  auto it = m.find(name);
  if (it == m.end()) throw std::invalid_argument("unknown aruco dictionary '" + name + "'");
  return it->second;
}

}  // namespace

Detection detect_board(const cv::Mat& image, const Board& board, const DetectOptions& opt) {
  cv::Mat grey;
  if (image.channels() == 3)
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else
    grey = image;
  Detection d;
  const cv::TermCriteria crit(cv::TermCriteria::EPS | cv::TermCriteria::COUNT,
                              opt.subpix_iterations, opt.subpix_epsilon);
  const cv::Size win(opt.subpix_half_window, opt.subpix_half_window);
  if (board.kind == BoardKind::chessboard) {
    int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
    if (opt.fast_check) flags |= cv::CALIB_CB_FAST_CHECK;
    d.found = cv::findChessboardCorners(grey, {board.cols, board.rows}, d.corners, flags);
    if (!d.found) {
      d.corners.clear();
      return d;
    }
    cv::Size w = win;
    if (opt.adapt_window) {
      double dmin = 1e9;  // smallest spacing of neighbouring corners (px)
      for (int r = 0; r < board.rows; ++r)
        for (int c = 0; c < board.cols; ++c) {
          const cv::Point2f p = d.corners[static_cast<size_t>(r * board.cols + c)];
          if (c + 1 < board.cols)
            dmin = std::min(dmin,
                            cv::norm(p - d.corners[static_cast<size_t>(r * board.cols + c + 1)]));
          if (r + 1 < board.rows)
            dmin = std::min(dmin,
                            cv::norm(p - d.corners[static_cast<size_t>((r + 1) * board.cols + c)]));
        }
      const int h = std::max(2, std::min(win.width, static_cast<int>(0.4 * dmin)));
      w = {h, h};
    }
    cv::cornerSubPix(grey, d.corners, w, {-1, -1}, crit);
    d.ids.resize(d.corners.size());
    for (size_t i = 0; i < d.ids.size(); ++i) d.ids[i] = static_cast<int>(i);
    return d;
  }
  auto dict = cv::aruco::getPredefinedDictionary(dictionary_id(board.dictionary));
  auto cb =
      cv::aruco::CharucoBoard::create(board.cols, board.rows, static_cast<float>(board.square_m),
                                      static_cast<float>(board.marker_m), dict);
  std::vector<int> marker_ids;
  std::vector<std::vector<cv::Point2f>> marker_corners;
  cv::aruco::detectMarkers(grey, dict, marker_corners, marker_ids);
  if (marker_ids.empty()) return d;
  cv::Mat corners, ids;
  cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, cb, corners, ids);
  if (ids.total() < 6) return d;
  corners.reshape(2, 1).copyTo(d.corners);
  ids.reshape(1, 1).copyTo(d.ids);
  d.found = true;  // interpolateCornersCharuco already refines to sub-pixel
  return d;
}

}  // namespace sg::calib
