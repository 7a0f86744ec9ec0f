// `stereograsp calibrate`: stereo calibration from chessboard or ChArUco views.
//
//   stereograsp calibrate --left 'calib/left*.jpg' --right 'calib/right*.jpg' --board 9x6
//       --square 25mm --out stereo.yaml [--plot errors.png] [--drop-outliers] [--json]
//   ChArUco: --pattern charuco --board 7x5 --square 30mm --marker 22mm --dictionary DICT_4X4_50
//
// --left/--right take a glob, a folder (all images in it, sorted) or a comma-separated list.
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "calib/board.hpp"
#include "calib/calibrate_stereo.hpp"
#include "calib/calibration_report.hpp"
#include "command.hpp"
#include "image_list.hpp"

namespace {

struct CalibArgs {
  std::string left, right, pattern = "chessboard", board = "9x6", square, marker,
                           dictionary = "DICT_4X4_50";
  std::string out, plot;
  int subpix = 11;
  double alpha = 0.0;
  bool drop_outliers = false, json = false, quiet = false, fix_k3 = false, rational = false,
       separate_intrinsics = false;
};

nlohmann::json mat_json(const cv::Mat& m) {
  nlohmann::json j = nlohmann::json::array();
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) j.push_back(m.at<double>(r, c));
  return j;
}

void run(const CalibArgs& a) {
  sg::calib::CalibrateOptions o;
  try {
    const auto [cols, rows] = sg::calib::parse_grid(a.board);
    o.board.cols = cols;
    o.board.rows = rows;
    o.board.square_m = sg::calib::parse_length(a.square);
    if (a.pattern == "charuco") {
      o.board.kind = sg::calib::BoardKind::charuco;
      if (a.marker.empty()) throw std::invalid_argument("--marker is required for a charuco board");
      o.board.marker_m = sg::calib::parse_length(a.marker);
      o.board.dictionary = a.dictionary;
    } else if (a.pattern != "chessboard") {
      throw std::invalid_argument("--pattern must be chessboard or charuco, not '" + a.pattern +
                                  "'");
    }
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  o.detect.subpix_half_window = a.subpix;
  o.drop_outliers = a.drop_outliers;
  if (a.fix_k3) o.camera_flags |= cv::CALIB_FIX_K3;
  if (a.rational) o.camera_flags |= cv::CALIB_RATIONAL_MODEL;
  o.refine_intrinsics = !a.separate_intrinsics;
  o.rectify_alpha = a.alpha;
  if (!a.quiet) o.progress = [](const std::string& s) { std::fprintf(stderr, "%s\n", s.c_str()); };
  std::vector<std::string> lf, rf;
  try {
    lf = sg::cli::expand_images(a.left, "--left");
    rf = sg::cli::expand_images(a.right, "--right");
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  sg::calib::CalibrationReport rep;
  try {
    rep = sg::calib::calibrate_stereo_files(lf, rf, o);
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 1);
  }
  try {
    sg::calib::save_stereo_calibration(a.out, rep.calib);
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  if (!a.plot.empty() && !cv::imwrite(a.plot, sg::calib::plot_view_errors(rep)))
    throw sg::cli::Failure("cannot write plot " + a.plot, 2);
  if (a.json) {
    nlohmann::json views = nlohmann::json::array();
    for (const auto& v : rep.views)
      views.push_back({{"left", v.left},
                       {"right", v.right},
                       {"used", v.used},
                       {"status", v.status},
                       {"outlier", v.outlier},
                       {"rms_left", v.rms_left},
                       {"rms_right", v.rms_right},
                       {"rms_stereo", v.rms_stereo}});
    const auto& c = rep.calib;
    nlohmann::json j = {{"rms_left", c.rms_left},
                        {"rms_right", c.rms_right},
                        {"rms_stereo", c.rms_stereo},
                        {"views_used", rep.views_used},
                        {"views_rejected", rep.views_rejected},
                        {"image_size", {c.image_size.width, c.image_size.height}},
                        {"K1", mat_json(c.K1)},
                        {"D1", mat_json(c.D1)},
                        {"K2", mat_json(c.K2)},
                        {"D2", mat_json(c.D2)},
                        {"R", mat_json(c.R)},
                        {"T", mat_json(c.T)},
                        {"baseline_m", c.baseline()},
                        {"coverage_left", rep.coverage_left},
                        {"coverage_right", rep.coverage_right},
                        {"tilt_spread_deg", rep.tilt_spread_deg},
                        {"warnings", rep.warnings},
                        {"views", views},
                        {"output", a.out}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << sg::calib::format_view_table(rep);
    for (const auto& w : rep.warnings) std::cout << "warning: " << w << "\n";
    std::cout << "wrote " << a.out << "\n";
  }
}

void add_calibrate(CLI::App& app) {
  auto a = std::make_shared<CalibArgs>();
  auto* c = app.add_subcommand("calibrate", "Stereo calibration from chessboard/ChArUco views");
  c->group("Calibration");
  c->add_option("--left", a->left, "Left images: glob, folder or comma-separated list")->required();
  c->add_option("--right", a->right, "Right images: glob, folder or comma-separated list")
      ->required();
  c->add_option("--pattern", a->pattern, "chessboard (default) or charuco");
  c->add_option("--board", a->board,
                "Chessboard inner corners / ChArUco squares, WxH (default 9x6)");
  c->add_option("--square", a->square, "square size with its unit (mm, cm or m), e.g. 25mm")
      ->required();
  c->add_option("--marker", a->marker, "ChArUco marker size with its unit (mm, cm or m)");
  c->add_option("--dictionary", a->dictionary, "ChArUco dictionary (default DICT_4X4_50)");
  c->add_option("-o,--out", a->out, "Output calibration YAML")->required();
  c->add_option("--plot", a->plot, "Write the per-view error plot to this PNG");
  c->add_option("--subpix", a->subpix, "cornerSubPix half window (default 11)");
  c->add_option("--alpha", a->alpha, "stereoRectify alpha (0 valid pixels only .. 1 all pixels)");
  c->add_flag("--drop-outliers", a->drop_outliers, "Remove outlier views and calibrate again");
  c->add_flag("--fix-k3", a->fix_k3,
              "Keep k3 at 0 (lenses with moderate distortion; docs/calibration.md)");
  c->add_flag("--rational", a->rational,
              "Rational distortion model k1-k6 (wide-angle lenses; needs many views)");
  c->add_flag("--separate-intrinsics", a->separate_intrinsics,
              "Keep each camera's own intrinsics in the stereo step (CALIB_FIX_INTRINSIC)");
  c->add_flag("--quiet", a->quiet, "No progress on stderr");
  c->add_flag("--json", a->json, "Print the result as JSON");
  c->callback([a] { run(*a); });
}

}  // namespace

SG_CLI_COMMAND(calibrate, add_calibrate);
