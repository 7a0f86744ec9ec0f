// Eye-to-hand calibration ("Workpiece Recognition and Grasping System Based on Binocular Stereo
// Vision", sec. 4.3): the cameras are fixed on a bracket, the arm carries a board. From N arm poses
// T_base_gripper and the board poses T_cam_board seen by the left camera, solve T_base_cam (and the
// board's mount T_gripper_board) with every OpenCV hand-eye solver (cv::calibrateHandEye: Tsai,
// Park, Horaud, Andreff, Daniilidis; cv::calibrateRobotWorldHandEye: Shah, Li), report each one's
// residual and keep the best.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/affine.hpp>

#include <string>
#include <vector>

#include "calib/board.hpp"
#include "calib/hand_eye_file.hpp"

namespace sg::calib {

struct HandEyeSolution {
  std::string method;       // "tsai", "park", "horaud", "andreff", "daniilidis", "shah", "li"
  bool ok = false;          // the solver returned a finite proper rotation
  cv::Affine3d T_base_cam;  // left camera in the robot base frame
  cv::Affine3d T_gripper_board;
  double rms_mm = 0, rms_deg = 0;  // residual of T_cam_board predicted vs measured, over views
  double max_mm = 0, max_deg = 0;
};

struct HandEyeResult {
  std::vector<HandEyeSolution> solutions;  // one per method, in the order above
  int best = -1;                           // index of the smallest residual (mm + deg)
  const HandEyeSolution& chosen() const { return solutions.at(static_cast<size_t>(best)); }
};

// Needs >= 3 views with enough rotation between them. Throws std::invalid_argument for unequal
// counts or too few views, std::runtime_error when no method gives a solution.
HandEyeResult solve_eye_to_hand(const std::vector<cv::Affine3d>& T_base_gripper,
                                const std::vector<cv::Affine3d>& T_cam_board);

// Board pose in the left camera from an image (detect + cv::solvePnP). Returns false when the
// board is not found.
bool board_pose(const cv::Mat& image, const Board& board, const cv::Mat& K, const cv::Mat& D,
                cv::Affine3d& T_cam_board);

// The board pose in each of the left-camera images (board_pose), in order: the views
// `stereograsp handeye --images` gives solve_eye_to_hand. Throws std::invalid_argument
// "board (chessboard 9x6 25mm) not found in NAME" for the first image without it, NAME being
// names[i] or, without names, "view i".
std::vector<cv::Affine3d> board_poses(const std::vector<cv::Mat>& images, const Board& board,
                                      const cv::Mat& K, const cv::Mat& D,
                                      const std::vector<std::string>& names = {});

// Arm poses file: YAML with `poses`, a list of 4x4 matrices T_base_gripper (metres). Throws
// std::runtime_error naming the file on bad content.
std::vector<cv::Affine3d> load_poses(const std::string& path, const std::string& key = "poses");
void save_poses(const std::string& path, const std::vector<cv::Affine3d>& poses,
                const std::string& key = "poses");

// The result as a hand-eye file (calib/hand_eye_file.hpp): the chosen solution, its residual
// and every method's residual. Write it with calib::save_hand_eye.
HandEyeFile hand_eye_file(const HandEyeResult& result);

}  // namespace sg::calib
