// `stereograsp stereo-match`: feature matches on a stereo pair -> epipolar filter -> ZNCC region
// matching with sub-pixel refinement and left-right check ("Workpiece Recognition and Grasping
// System Based on Binocular Stereo Vision", sec. 4.2).
//
//   stereograsp stereo-match --calib stereo.yaml LEFT RIGHT [--z-min 0.4m] [--z-max 0.9m] --json
//   stereograsp stereo-match --rectified LEFT RIGHT --min-disp 0 --max-disp 64 --json
//   ... --draw OUT.png   (top: all feature matches, red = rejected; bottom: kept pairs)
//
// JSON: {"counts": {"features_left", "features_right", "input", "epipolar", "region",
// "left_right"}, "matches": [{"xl","yl","xr","disparity","score","confidence",
// "disparity_sigma"[, "X","Y","Z","sigma_z"]}]} in rectified pixel coordinates (3-D in metres,
// left camera frame, with --calib).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <nlohmann/json.hpp>

#include <iostream>
#include <memory>
#include <optional>

#include "calib/board.hpp"
#include "calib/stereo_calibration.hpp"
#include "command.hpp"
#include "features/extractor.hpp"
#include "features/matching.hpp"
#include "stereo/rectifier.hpp"
#include "stereo/stereo_matcher.hpp"
#include "stereo/triangulate.hpp"

namespace {

struct MatchArgs {
  std::string calib, left, right, draw, detector = "surf", descriptor = "freak";
  std::string z_min = "0.3m", z_max = "1.5m";
  bool rectified = false, json = false;
  double min_disp = 0, max_disp = 64, row_tol = 2.0, min_score = 0.8, lr_tol = 1.0, radius = 3.0;
  int half_window = 5;
};

cv::Mat read_image(const std::string& p) {
  cv::Mat m = cv::imread(p, cv::IMREAD_COLOR);
  if (m.empty()) throw sg::cli::Failure("cannot read image " + p, 2);
  return m;
}

cv::Mat draw_result(const cv::Mat& l, const cv::Mat& r,
                    const std::vector<sg::stereo::PointPair>& in,
                    const sg::stereo::StereoMatchResult& res) {
  cv::Mat top, bottom;
  cv::hconcat(l, r, top);
  top.copyTo(bottom);
  std::vector<bool> kept(in.size(), false);
  for (const auto& k : res.kept) kept[static_cast<size_t>(k.index)] = true;
  const cv::Point2f off(static_cast<float>(l.cols), 0);
  for (size_t i = 0; i < in.size(); ++i)
    cv::line(top, in[i].left, in[i].right + off,
             kept[i] ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
  for (const auto& k : res.kept) {
    const cv::Point2f a(static_cast<float>(k.xl), static_cast<float>(k.yl));
    const cv::Point2f b(static_cast<float>(k.xr), static_cast<float>(k.yl));
    cv::line(bottom, a, b + off, cv::Scalar(0, 200, 0), 1, cv::LINE_AA);
    cv::circle(bottom, a, 3, cv::Scalar(255, 128, 0), 1, cv::LINE_AA);
    cv::circle(bottom, b + off, 3, cv::Scalar(255, 128, 0), 1, cv::LINE_AA);
  }
  cv::putText(top, "(a) feature matches: " + std::to_string(in.size()), {8, 20},
              cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 255, 255}, 2);
  cv::putText(bottom, "(b) epipolar + region matching: " + std::to_string(res.kept.size()), {8, 20},
              cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 255, 255}, 2);
  cv::Mat out;
  cv::vconcat(top, bottom, out);
  return out;
}

void run(const MatchArgs& a) {
  if (a.rectified == !a.calib.empty())
    throw sg::cli::Failure("give exactly one of --calib FILE or --rectified", 2);
  cv::Mat left = read_image(a.left), right = read_image(a.right);
  if (left.size() != right.size())
    throw sg::cli::Failure("images differ in size: " + a.left + " and " + a.right, 2);
  sg::stereo::StereoMatchOptions opt;
  std::optional<sg::stereo::RectifiedRig> rig;
  if (!a.calib.empty()) {
    sg::calib::StereoCalibration c;
    try {
      c = sg::calib::load_stereo_calibration(a.calib);
    } catch (const std::exception& e) {
      throw sg::cli::Failure(e.what(), 2);
    }
    if (left.size() != c.image_size)
      throw sg::cli::Failure("image " + a.left + " is " + std::to_string(left.cols) + "x" +
                                 std::to_string(left.rows) + " but the calibration " + a.calib +
                                 " is for " + std::to_string(c.image_size.width) + "x" +
                                 std::to_string(c.image_size.height),
                             2);
    const sg::stereo::Rectifier rect(c);
    const auto pair = rect.rectify(left, right);
    left = pair.left;
    right = pair.right;
    rig.emplace(rect.calibration());
    try {
      opt.epipolar = sg::stereo::limits_for_depth_range(
          rig->focal(), rig->baseline(), sg::calib::parse_length(a.z_min),
          sg::calib::parse_length(a.z_max), a.row_tol);
    } catch (const std::exception& e) {
      throw sg::cli::Failure(e.what(), 2);
    }
  } else {
    if (!(a.max_disp > a.min_disp)) throw sg::cli::Failure("--max-disp must exceed --min-disp", 2);
    opt.epipolar.min_disparity = a.min_disp;
    opt.epipolar.max_disparity = a.max_disp;
    opt.epipolar.max_row_difference = a.row_tol;
  }
  opt.region.half_window = a.half_window;
  opt.region.min_score = a.min_score;
  opt.region.lr_tolerance = a.lr_tol;
  opt.region.search_radius = a.radius;

  const auto det = sg::features::parse_detector(a.detector);
  const auto des = sg::features::parse_descriptor(a.descriptor);
  if (!det || !des) throw sg::cli::Failure("unknown --detector or --descriptor", 2);
  sg::features::Features fl, fr;
  std::vector<cv::DMatch> dm;
  try {
    auto ex = sg::features::make_extractor(*det, *des);
    fl = ex.extract(left);
    fr = ex.extract(right);
    dm = sg::features::match_descriptors(fl.descriptors, fr.descriptors, ex.norm());
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 1);
  }
  std::vector<sg::stereo::PointPair> pairs;
  for (const auto& m : dm)
    pairs.push_back({fl.keypoints[static_cast<size_t>(m.queryIdx)].pt,
                     fr.keypoints[static_cast<size_t>(m.trainIdx)].pt});
  const auto res = sg::stereo::match_stereo(left, right, pairs, opt);
  if (!a.draw.empty() && !cv::imwrite(a.draw, draw_result(left, right, pairs, res)))
    throw sg::cli::Failure("cannot write " + a.draw, 2);

  nlohmann::json ms = nlohmann::json::array();
  for (const auto& k : res.kept) {
    nlohmann::json j = {{"xl", k.xl},
                        {"yl", k.yl},
                        {"xr", k.xr},
                        {"disparity", k.disparity},
                        {"score", k.score},
                        {"confidence", k.confidence},
                        {"disparity_sigma", k.disparity_sigma}};
    if (rig) {
      const auto t = rig->triangulate(k.xl, k.yl, k.disparity, k.disparity_sigma);
      j["X"] = t.p.x;
      j["Y"] = t.p.y;
      j["Z"] = t.p.z;
      j["sigma_z"] = t.sigma_z;
    }
    ms.push_back(j);
  }
  const nlohmann::json counts = {{"features_left", fl.keypoints.size()},
                                 {"features_right", fr.keypoints.size()},
                                 {"input", res.counts.input},
                                 {"epipolar", res.counts.epipolar},
                                 {"region", res.counts.region},
                                 {"left_right", res.counts.left_right}};
  if (a.json) {
    std::cout << nlohmann::json{{"counts", counts},
                                {"disparity_range",
                                 {opt.epipolar.min_disparity, opt.epipolar.max_disparity}},
                                {"matches", ms}}
                     .dump(2)
              << "\n";
  } else {
    std::printf(
        "features %zu / %zu, matches %d -> epipolar %d -> region %d -> left-right %d kept\n",
        fl.keypoints.size(), fr.keypoints.size(), res.counts.input, res.counts.epipolar,
        res.counts.region, res.counts.left_right);
  }
}

void add_stereo_match(CLI::App& app) {
  auto a = std::make_shared<MatchArgs>();
  auto* c = app.add_subcommand("stereo-match", "Epipolar-filtered, region-matched stereo pairs");
  c->group("Vision");
  c->add_option("--calib", a->calib, "Stereo calibration YAML (images are rectified with it)");
  c->add_flag("--rectified", a->rectified, "The pair is already rectified (e.g. Middlebury)");
  c->add_option("LEFT", a->left, "Left image")->required();
  c->add_option("RIGHT", a->right, "Right image")->required();
  c->add_option("--z-min", a->z_min,
                "nearest working depth with its unit (mm, cm or m; default 0.3m)");
  c->add_option("--z-max", a->z_max,
                "farthest working depth with its unit (mm, cm or m; default 1.5m)");
  c->add_option("--min-disp", a->min_disp, "Smallest disparity (px) with --rectified");
  c->add_option("--max-disp", a->max_disp, "Largest disparity (px) with --rectified");
  c->add_option("--row-tol", a->row_tol, "Row difference allowed by the epipolar filter (px)");
  c->add_option("--window", a->half_window, "ZNCC half window (px, default 5 -> 11x11)");
  c->add_option("--min-score", a->min_score, "ZNCC a match needs (default 0.8)");
  c->add_option("--lr-tol", a->lr_tol, "Left-right check tolerance (px, default 1)");
  c->add_option("--radius", a->radius,
                "Search radius around the feature disparity (px, default 3)");
  c->add_option("--detector", a->detector, "Feature detector (default surf)");
  c->add_option("--descriptor", a->descriptor, "Feature descriptor (default freak)");
  c->add_option("-o,--draw", a->draw, "Draw the matches before / after to this PNG");
  c->add_flag("--json", a->json, "Print the result as JSON");
  c->callback([a] { run(*a); });
}

}  // namespace

SG_CLI_COMMAND(stereo_match, add_stereo_match);
