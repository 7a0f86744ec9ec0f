// `stereograsp handeye`: eye-to-hand calibration (cameras on a bracket, board on the arm).
//
//   stereograsp handeye --calib stereo.yaml --poses arm_poses.yaml --images 'he/left*.png'
//       --board 9x6 --square 25mm --out handeye.yaml [--json]
//   stereograsp handeye --poses arm_poses.yaml --board-poses board_poses.yaml --out handeye.yaml
//
// arm_poses.yaml: `poses`, a list of 4x4 T_base_gripper (metres), one per image, in image order.
// board_poses.yaml: `poses`, a list of 4x4 T_cam_board (left camera), instead of the images.
#include <opencv2/imgcodecs.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

#include "calib/board.hpp"
#include "calib/handeye.hpp"
#include "calib/stereo_calibration.hpp"
#include "command.hpp"
#include "image_list.hpp"

namespace {

struct HandEyeArgs {
  std::string calib, poses, images, board_poses, board = "9x6", square = "25mm", out;
  bool json = false;
};

void run(const HandEyeArgs& a) {
  std::vector<cv::Affine3d> arm, boards;
  try {
    arm = sg::calib::load_poses(a.poses);
    if (!a.board_poses.empty()) {
      boards = sg::calib::load_poses(a.board_poses);
    } else {
      if (a.images.empty() || a.calib.empty())
        throw std::invalid_argument("give --images and --calib, or --board-poses");
      const auto c = sg::calib::load_stereo_calibration(a.calib);
      sg::calib::Board b;
      const auto [cols, rows] = sg::calib::parse_grid(a.board);
      b.cols = cols;
      b.rows = rows;
      b.square_m = sg::calib::parse_length(a.square);
      const auto files = sg::cli::expand_images(a.images, "--images");
      if (files.size() != arm.size())
        throw std::invalid_argument(std::to_string(files.size()) + " images but " +
                                    std::to_string(arm.size()) + " arm poses in " + a.poses);
      std::vector<cv::Mat> images;
      for (const auto& f : files) {
        images.push_back(cv::imread(f, cv::IMREAD_GRAYSCALE));
        if (images.back().empty()) throw std::invalid_argument("cannot read image " + f);
      }
      boards = sg::calib::board_poses(images, b, c.K1, c.D1, files);
    }
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  sg::calib::HandEyeResult r;
  try {
    r = sg::calib::solve_eye_to_hand(arm, boards);
    sg::calib::save_hand_eye(a.out, sg::calib::hand_eye_file(r));
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 1);
  }
  const auto& b = r.chosen();
  if (a.json) {
    nlohmann::json methods = nlohmann::json::array();
    for (const auto& s : r.solutions)
      methods.push_back({{"method", s.method},
                         {"ok", s.ok},
                         {"rms_mm", s.rms_mm},
                         {"rms_deg", s.rms_deg},
                         {"max_mm", s.max_mm},
                         {"max_deg", s.max_deg}});
    nlohmann::json T = nlohmann::json::array();
    for (int i = 0; i < 16; ++i) T.push_back(b.T_base_cam.matrix.val[i]);
    std::cout << nlohmann::json{{"method", b.method}, {"rms_mm", b.rms_mm},  {"rms_deg", b.rms_deg},
                                {"T_base_cam", T},    {"views", arm.size()}, {"methods", methods},
                                {"output", a.out}}
                     .dump(2)
              << "\n";
  } else {
    for (const auto& s : r.solutions)
      std::printf("%-10s %s residual %.3f mm, %.3f deg\n", s.method.c_str(), s.ok ? "  " : "no",
                  s.rms_mm, s.rms_deg);
    std::printf("kept %s; wrote %s\n", b.method.c_str(), a.out.c_str());
  }
}

void add_handeye(CLI::App& app) {
  auto a = std::make_shared<HandEyeArgs>();
  auto* c =
      app.add_subcommand("handeye", "Eye-to-hand calibration: T_base_cam from arm and board poses");
  c->group("Calibration");
  c->add_option("--poses", a->poses, "YAML with `poses`: 4x4 T_base_gripper per view (m)")
      ->required();
  c->add_option("--images", a->images,
                "Left-camera board images (glob, folder or list), one per pose");
  c->add_option("--calib", a->calib,
                "Stereo calibration YAML (left intrinsics for the board poses)");
  c->add_option("--board-poses", a->board_poses,
                "YAML with `poses`: 4x4 T_cam_board per view, instead of images");
  c->add_option("--board", a->board, "Chessboard inner corners WxH (default 9x6)");
  c->add_option("--square", a->square, "square size with its unit (mm, cm or m; default 25mm)");
  c->add_option("-o,--out", a->out, "Output YAML (T_base_cam and every method's residual)")
      ->required();
  c->add_flag("--json", a->json, "Print the result as JSON");
  c->callback([a] { run(*a); });
}

}  // namespace

SG_CLI_COMMAND(handeye, add_handeye);
