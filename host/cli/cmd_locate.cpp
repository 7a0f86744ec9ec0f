// `stereograsp locate`: the workpiece's 6-D pose and grasp in one stereo pair.
//
//   stereograsp locate --calib stereo.yaml --handeye handeye.yaml --model part.yaml LEFT RIGHT
//       [--z-min 0.4m --z-max 1.2m] [--threads 2] [--upsample 1.5] [--option KEY=VALUE ...] --json
//   stereograsp locate --list-options      every KEY with its default, range and meaning
//
// --option sets any locate option by its cell.yaml key (locate/locate_option_table.hpp); a length
// (key ending in _m) takes its unit (--option same_point_m=3mm). The named flags win over
// --option.
//
// JSON (best instance at top level, every instance in "instances"): found, position_cam (m),
// quaternion_cam (w x y z), position_base, quaternion_base, grasp_base {position, quaternion},
// inliers, stereo_points, reprojection_px, sigma_position_m, sigma_rotation_deg, centre_px,
// correlation (ECC of the aligned face), lr_disagreement_px (RMS misfit of the left and right
// aligned faces to one rigid pose, -1 when the right face did not align), pose_source
// (both_faces | both_faces_reseeded | both_faces_left_seed | left_face_and_stereo_points |
// both_images_joint | stereo_points), joint_refined (the position refined on both images at
// once, LocateOptions::joint_refine), tilt_from_table (the tilt taken from the table,
// LocateOptions::table_prior), found_by (keypoints | outline | plane_view: what proposed the
// candidate; inliers 0 but for keypoints), timings_ms {rectify, features, match, homography,
// stereo, centre, pose, align, total}, rejected (one line per candidate turned down, why) and
// rejected_reasons (their reasons). Nothing found: found false with reason (sg::locate::Reason,
// locate_stages.hpp): no_match | too_few_inliers | implausible_outline | left_alignment_failed |
// few_stereo_matches | no_pose | right_alignment_failed | stereo_disagreement | not_planar |
// high_reprojection | centre_mismatch | uncertain_pose | out_of_depth_range, exit 0.
#include <opencv2/imgcodecs.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "calib/hand_eye_file.hpp"
#include "calib/stereo_calibration.hpp"
#include "command.hpp"
#include "geometry/rotation.hpp"
#include "length_arg.hpp"
#include "locate/locate_option_table.hpp"
#include "locate/locator.hpp"

namespace {

struct LocateArgs {
  std::string calib, handeye, model, left, right, z_min, z_max;
  int threads = 1;
  double upsample = sg::locate::LocateOptions{}.upsample;
  std::vector<std::string> options;
  bool json = false, list = false;
  CLI::Option *threads_opt = nullptr, *upsample_opt = nullptr;
};

void list_options() {
  const sg::locate::LocateOptions d;
  for (const auto& i : sg::locate::locate_option_table())
    std::printf("%-26s %-10g [%g, %g]%s%s  %s\n", i.key, i.get(d), i.lo, i.hi, *i.unit ? " " : "",
                i.unit, i.help);
}

// KEY=VALUE -> the option; one line naming the argument on a bad one.
void apply_option(sg::locate::LocateOptions& opt, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos || eq == 0)
    throw sg::cli::Failure("--option " + kv + ": expected KEY=VALUE", 2);
  const std::string key = kv.substr(0, eq), text = kv.substr(eq + 1);
  const sg::locate::LocateOptionInfo* info = sg::locate::find_locate_option(key);
  if (!info)
    throw sg::cli::Failure("--option " + kv + ": " + key +
                               " is not a locate option (stereograsp locate --list-options)",
                           2);
  try {
    double v = 0;
    if (std::string(info->unit) == "m") {
      try {
        v = sg::calib::parse_length(text);
      } catch (const std::invalid_argument& e) {
        throw sg::cli::Failure("--option " + kv + ": " + key + ": " + e.what(), 2);
      }
    } else {
      size_t used = 0;
      v = std::stod(text, &used);
      if (used != text.size()) throw std::invalid_argument("not a number");
    }
    sg::locate::set_locate_option(opt, key, v);
  } catch (const sg::cli::Failure&) {
    throw;
  } catch (const std::exception& e) {
    const std::string why = dynamic_cast<const std::invalid_argument*>(&e) &&
                                    std::string(e.what()).find(key) != std::string::npos
                                ? e.what()
                                : key + " must be a number, got '" + text + "'";
    throw sg::cli::Failure("--option " + kv + ": " + why, 2);
  }
}

nlohmann::json vec(const cv::Vec3d& v) {
  return {v[0], v[1], v[2]};
}

nlohmann::json quat(const cv::Matx33d& R) {  // (w, x, y, z), w >= 0
  const cv::Vec4d q = sg::geometry::quaternion_wxyz(R);
  return {q[0], q[1], q[2], q[3]};
}

nlohmann::json instance_json(const sg::locate::Instance& in) {
  return {{"position_cam", vec(in.T_cam_obj.translation())},
          {"quaternion_cam", quat(in.T_cam_obj.rotation())},
          {"position_base", vec(in.T_base_obj.translation())},
          {"quaternion_base", quat(in.T_base_obj.rotation())},
          {"grasp_base",
           {{"position", vec(in.T_base_grasp.translation())},
            {"quaternion", quat(in.T_base_grasp.rotation())}}},
          {"inliers", in.inliers},
          {"stereo_points", in.stereo_points},
          {"reprojection_px", in.reprojection_px},
          {"sigma_position_m", vec(in.sigma_position)},
          {"sigma_rotation_deg", vec(in.sigma_rotation * (180.0 / CV_PI))},
          {"centre_px", {in.centre_px.x, in.centre_px.y}},
          {"correlation", in.correlation},
          {"lr_disagreement_px", in.lr_disagreement_px},
          {"pose_source", in.pose_source},
          {"joint_refined", in.joint_refined},
          {"tilt_from_table", in.tilt_from_table},
          {"found_by", in.found_by}};
}

void run(const LocateArgs& a) {
  if (a.list) {
    list_options();
    return;
  }
  for (const char* what : {"--calib", "--handeye", "--model"})
    if ((std::string(what) == "--calib"     ? a.calib
         : std::string(what) == "--handeye" ? a.handeye
                                            : a.model)
            .empty())
      throw sg::cli::Failure(std::string(what) + " is required", 2);
  if (a.left.empty() || a.right.empty())
    throw sg::cli::Failure("the LEFT and RIGHT images are required", 2);
  sg::locate::LocateOptions opt;
  for (const std::string& kv : a.options) apply_option(opt, kv);
  if (!a.z_min.empty()) opt.z_min = sg::cli::length_arg(a.z_min, "z-min");
  if (!a.z_max.empty()) opt.z_max = sg::cli::length_arg(a.z_max, "z-max");
  if (a.threads_opt->count()) opt.threads = a.threads;
  if (a.upsample_opt->count()) opt.upsample = a.upsample;
  try {
    sg::locate::check_locate_options(opt);
  } catch (const std::invalid_argument& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  sg::calib::StereoCalibration calib;
  sg::calib::HandEyeFile he;
  sg::locate::WorkpieceModel model;
  try {
    calib = sg::calib::load_stereo_calibration(a.calib);
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  try {
    he = sg::calib::load_hand_eye(a.handeye);
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  try {
    model = sg::locate::load_model(a.model);
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  const cv::Mat left = cv::imread(a.left, cv::IMREAD_COLOR),
                right = cv::imread(a.right, cv::IMREAD_COLOR);
  if (left.empty()) throw sg::cli::Failure("cannot read image " + a.left, 2);
  if (right.empty()) throw sg::cli::Failure("cannot read image " + a.right, 2);
  sg::locate::LocateResult r;
  try {
    sg::locate::Locator loc(std::move(model), calib, he.T_base_cam, opt);
    r = loc.locate(left, right);
  } catch (const std::invalid_argument& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  const auto& t = r.timings_ms;
  nlohmann::json j{{"found", r.found}};
  if (r.found) {
    j.update(instance_json(r.instances.front()));
  } else {
    j["reason"] = sg::locate::to_string(r.reason);
  }
  j["instances"] = nlohmann::json::array();
  for (const auto& in : r.instances) j["instances"].push_back(instance_json(in));
  j["features"] = r.features;
  j["matches"] = r.matches;
  j["rejected"] = r.rejected;
  j["rejected_reasons"] = nlohmann::json::array();
  for (const auto why : r.rejected_reasons)
    j["rejected_reasons"].push_back(sg::locate::to_string(why));
  j["timings_ms"] = {{"rectify", t.rectify}, {"features", t.features},
                     {"match", t.match},     {"homography", t.homography},
                     {"stereo", t.stereo},   {"centre", t.centre},
                     {"pose", t.pose},       {"align", t.align},
                     {"total", t.total}};
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  if (!r.found) {
    std::cout << "not found: " << sg::locate::to_string(r.reason) << " (" << t.total << " ms)\n";
    return;
  }
  for (const auto& in : r.instances) {
    const cv::Vec3d p = in.T_base_grasp.translation();
    std::printf("instance: base grasp (%.4f, %.4f, %.4f) m, %d inliers, %.2f px\n", p[0], p[1],
                p[2], in.inliers, in.reprojection_px);
  }
  std::printf("total %.2f ms\n", t.total);
}

void add_locate(CLI::App& app) {
  auto args = std::make_shared<LocateArgs>();
  auto* c = app.add_subcommand("locate", "The workpiece's 6-D pose and grasp in a stereo pair");
  c->group("Vision");
  c->add_option("--calib", args->calib, "stereo calibration YAML (required)");
  c->add_option("--handeye", args->handeye, "hand-eye YAML (T_base_cam) (required)");
  c->add_option("--model", args->model, "workpiece model YAML (required)");
  c->add_option("left", args->left, "left image");
  c->add_option("right", args->right, "right image");
  c->add_option("--z-min", args->z_min,
                "nearest working depth with its unit (mm, cm or m; default 0.4m)");
  c->add_option("--z-max", args->z_max,
                "farthest working depth with its unit (mm, cm or m; default 1.2m)");
  args->threads_opt =
      c->add_option("--threads", args->threads, "1, or 2 (right image on a second thread)")
          ->check(CLI::Range(1, 2));
  args->upsample_opt =
      c->add_option("--upsample", args->upsample,
                    "left image resampled by this before feature extraction (1: off; 1..4)")
          ->check(CLI::Range(1.0, 4.0));
  c->add_option("--option", args->options,
                "KEY=VALUE, any locate option by its cell.yaml key (repeatable; see "
                "--list-options)");
  c->add_flag("--list-options", args->list, "print every locate option, default and range");
  c->add_flag("--json", args->json, "JSON output");
  c->callback([args] { run(*args); });
}

}  // namespace

SG_CLI_COMMAND(locate, add_locate);
