// `stereograsp model create`: a workpiece model from reference views of its face.
//
//   stereograsp model create --out part.yaml --width 90mm --height 60mm [--thickness 35mm]
//       [--crop x,y,w,h | --mask MASK.png | --corners x,y,x,y,x,y,x,y]
//       [--detector surf --descriptor freak]
//       [--grasp-xyz 0,0,0 (m)] [--grasp-rpy 180,0,0 (deg)]
//       [--tilts 35,55,70 | --max-view-angle DEG |
//        --calibration C.yaml --handeye H.yaml [--max-depth 1.2m]]
//       [--scales 1,0.6,0.36] REF.png [REF2.png ...] [--json]
//   stereograsp model create --sim-part [--texture baboon] --out part.yaml   (simulator's part)
//
// --corners: the face photographed at an angle; its corners (top-left, top-right, bottom-right,
// bottom-left, px) in every image, rectified onto the face's size (locate::rectified_view).
// Sizes take a unit (m, mm). JSON: {"out", "keypoints", "views", "detector", "descriptor",
// "face_width", "face_height", "thickness", "tilts_deg", "scales"[, "max_view_angle_deg"]}.
// The simulated oblique views: --tilts as given ("none": the reference views only), or the tilts
// a view angle needs (locate::tilts_for_view_angle), given (--max-view-angle) or the steepest
// view the cell's left camera has of a part lying on the base's XY plane no deeper than
// --max-depth (--calibration with --handeye, locate::max_view_angle_deg). Default: ModelSpec's
// (35, 55, 70 deg).
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "calib/hand_eye_file.hpp"
#include "calib/stereo_calibration.hpp"
#include "command.hpp"
#include "length_arg.hpp"
#include "locate/face_rectify.hpp"
#include "locate/locator.hpp"
#include "locate/model_views.hpp"
#include "locate/workpiece_model.hpp"
#include "sim/workpiece_reference.hpp"

namespace {

struct ModelArgs {
  std::vector<std::string> images;
  std::string out, mask, crop, corners, width, height, thickness = "0m", detector = "surf",
                                                       descriptor = "freak", texture = "baboon";
  std::string grasp_xyz = "0,0,0", grasp_rpy = "0,0,0";
  std::string tilts, scales, calibration, handeye, max_depth;
  double max_view_angle = -1;  // deg; < 0: not given
  bool sim_part = false, json = false;
};

// The comma-separated numbers of `s` (each item wholly a number); false with the first item that
// is not one in `bad`.
bool parse_numbers(const std::string& s, std::vector<double>& v, std::string& bad) {
  v.clear();
  std::stringstream ss(s);
  for (std::string t; std::getline(ss, t, ',');) {
    size_t used = 0;
    try {
      v.push_back(std::stod(t, &used));
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != t.size()) {
      bad = t;
      return false;
    }
  }
  return true;
}

std::vector<double> numbers(const std::string& s, size_t n, const char* what) {
  std::vector<double> v;
  std::string bad;
  if (!parse_numbers(s, v, bad) || v.size() != n)
    throw sg::cli::Failure(std::string("--") + what + " '" + s + "': need " + std::to_string(n) +
                               " comma-separated numbers",
                           2);
  return v;
}

std::string num(double x) {
  std::ostringstream o;
  o << x;
  return o.str();
}

// A comma-separated list of numbers, each in [lo, hi].
std::vector<double> number_list(const std::string& s, double lo, double hi, const char* what) {
  std::vector<double> v;
  std::string bad;
  bool ok = parse_numbers(s, v, bad);
  for (size_t i = 0; ok && i < v.size(); ++i)
    if (!(v[i] >= lo && v[i] <= hi)) {
      ok = false;
      bad = num(v[i]);
    }
  if (!ok)
    throw sg::cli::Failure(std::string("--") + what + " '" + s + "': '" + bad +
                               "' is not a number in [" + num(lo) + ", " + num(hi) + "]",
                           2);
  if (v.empty())
    throw sg::cli::Failure(std::string("--") + what + " '" + s + "': no number given", 2);
  return v;
}

// The simulated views: --tilts, --max-view-angle or the cell's geometry, and --scales.
// Returns the view angle the tilts were chosen for (< 0: not from a view angle).
double choose_views(const ModelArgs& a, sg::locate::ModelSpec& spec) {
  const int ways =
      !a.tilts.empty() + (a.max_view_angle >= 0) + (!a.calibration.empty() || !a.handeye.empty());
  if (ways > 1)
    throw sg::cli::Failure("give one of --tilts, --max-view-angle or --calibration with --handeye",
                           2);
  if (a.calibration.empty() != a.handeye.empty())
    throw sg::cli::Failure(
        "--calibration and --handeye go together (the camera's view of the "
        "base's XY plane needs both)",
        2);
  if (!a.max_depth.empty() && a.calibration.empty())
    throw sg::cli::Failure("--max-depth goes with --calibration and --handeye", 2);
  if (!a.scales.empty()) spec.scales = number_list(a.scales, 0.05, 1.0, "scales");
  if (a.tilts == "none") {
    spec.tilts_deg.clear();
  } else if (!a.tilts.empty()) {
    spec.tilts_deg = number_list(a.tilts, 1.0, 85.0, "tilts");
  }
  double view = a.max_view_angle;
  if (!a.calibration.empty()) {
    try {
      const auto rig = sg::calib::load_stereo_calibration(a.calibration);
      const auto he = sg::calib::load_hand_eye(a.handeye);
      const double depth = a.max_depth.empty() ? sg::locate::LocateOptions{}.z_max
                                               : sg::cli::length_arg(a.max_depth, "max-depth");
      view = sg::locate::max_view_angle_deg(rig, he.T_base_cam, depth);
    } catch (const std::exception& e) {
      throw sg::cli::Failure(e.what(), 2);
    }
  }
  if (view >= 0) {
    if (view > 90) throw sg::cli::Failure("--max-view-angle: must be in [0, 90] deg", 2);
    spec.tilts_deg = sg::locate::tilts_for_view_angle(view);
  }
  return view;
}

void run(const ModelArgs& a) {
  if (a.out.empty()) throw sg::cli::Failure("--out FILE is required", 2);
  const auto det = sg::features::parse_detector(a.detector);
  const auto des = sg::features::parse_descriptor(a.descriptor);
  if (!det) throw sg::cli::Failure("unknown --detector '" + a.detector + "'", 2);
  if (!des) throw sg::cli::Failure("unknown --descriptor '" + a.descriptor + "'", 2);
  const std::vector<double> xyz = numbers(a.grasp_xyz, 3, "grasp-xyz");
  const std::vector<double> rpy = numbers(a.grasp_rpy, 3, "grasp-rpy");
  const double d2r = CV_PI / 180.0;
  cv::Matx33d Rx, Ry, Rz;
  cv::Rodrigues(cv::Vec3d(rpy[0] * d2r, 0, 0), Rx);
  cv::Rodrigues(cv::Vec3d(0, rpy[1] * d2r, 0), Ry);
  cv::Rodrigues(cv::Vec3d(0, 0, rpy[2] * d2r), Rz);
  const cv::Affine3d grasp(Rz * Ry * Rx, cv::Vec3d(xyz[0], xyz[1], xyz[2]));
  sg::locate::WorkpieceModel model;
  sg::locate::ModelSpec sim_views;  // the simulated views, copied into the spec below
  const double view_angle = choose_views(a, sim_views);
  try {
    if (a.sim_part) {
      auto tex = std::make_shared<const sg::sim::TextureSet>();
      sg::sim::WorkpieceSpec part;
      if (!tex->has(a.texture)) throw sg::cli::Failure("no texture '" + a.texture + "'", 2);
      part.texture = a.texture;
      sg::locate::ModelSpec spec = sg::sim::sim_model_spec(part, grasp);
      spec.detector = *det;
      spec.descriptor = *des;
      spec.tilts_deg = sim_views.tilts_deg;
      spec.scales = sim_views.scales;
      model = sg::sim::build_sim_model(tex, part, spec);
    } else {
      if (a.images.empty())
        throw sg::cli::Failure("give at least one reference image (or --sim-part)", 2);
      if (a.width.empty() || a.height.empty())
        throw sg::cli::Failure("--width and --height (face size with a unit) are required", 2);
      sg::locate::ModelSpec spec;
      spec.face_width = sg::cli::length_arg(a.width, "width");
      spec.face_height = sg::cli::length_arg(a.height, "height");
      spec.thickness = sg::cli::length_arg(a.thickness, "thickness", true);
      spec.detector = *det;
      spec.descriptor = *des;
      spec.T_obj_grasp = grasp;
      spec.tilts_deg = sim_views.tilts_deg;
      spec.scales = sim_views.scales;
      if (!a.corners.empty() && (!a.crop.empty() || !a.mask.empty()))
        throw sg::cli::Failure("--corners rectifies the face: give it without --crop or --mask", 2);
      std::array<cv::Point2f, 4> quad;
      if (!a.corners.empty()) {
        const auto c = numbers(a.corners, 8, "corners");
        for (size_t i = 0; i < 4; ++i)
          quad[i] = cv::Point2f(static_cast<float>(c[2 * i]), static_cast<float>(c[2 * i + 1]));
      }
      std::vector<sg::locate::ReferenceView> views;
      cv::Mat mask;
      if (!a.mask.empty()) {
        mask = cv::imread(a.mask, cv::IMREAD_GRAYSCALE);
        if (mask.empty()) throw sg::cli::Failure("cannot read mask " + a.mask, 2);
      }
      for (const auto& p : a.images) {
        sg::locate::ReferenceView v;
        v.image = cv::imread(p, cv::IMREAD_COLOR);
        if (v.image.empty()) throw sg::cli::Failure("cannot read image " + p, 2);
        if (!a.corners.empty()) {
          try {
            v = sg::locate::rectified_view(v.image, quad, spec.face_width, spec.face_height);
          } catch (const std::invalid_argument& e) {
            throw sg::cli::Failure(p + ": " + e.what(), 2);
          }
        }
        if (!a.crop.empty()) {
          const auto c = numbers(a.crop, 4, "crop");
          v.crop = cv::Rect(static_cast<int>(c[0]), static_cast<int>(c[1]), static_cast<int>(c[2]),
                            static_cast<int>(c[3]));
        }
        v.mask = mask;
        views.push_back(v);
      }
      model = sg::locate::build_model(views, spec);
    }
    sg::locate::save_model(a.out, model);
  } catch (const sg::cli::Failure&) {
    throw;
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  if (a.json) {
    nlohmann::json j{{"out", a.out},
                     {"keypoints", model.size()},
                     {"views", model.views},
                     {"detector", sg::features::to_string(model.detector)},
                     {"descriptor", sg::features::to_string(model.descriptor)},
                     {"face_width", model.face_width},
                     {"face_height", model.face_height},
                     {"thickness", model.thickness},
                     {"tilts_deg", sim_views.tilts_deg},
                     {"scales", sim_views.scales}};
    if (view_angle >= 0) j["max_view_angle_deg"] = view_angle;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "model " << a.out << ": " << model.size() << " keypoints ("
              << sg::features::to_string(model.detector) << "+"
              << sg::features::to_string(model.descriptor) << "), views at tilts";
    for (double t : sim_views.tilts_deg) std::cout << " " << num(t);
    std::cout << (sim_views.tilts_deg.empty() ? " none" : " deg");
    if (view_angle >= 0) std::cout << " (steepest view " << num(view_angle) << " deg)";
    std::cout << ", scales";
    for (double x : sim_views.scales) std::cout << " " << num(x);
    std::cout << "\n";
  }
}

void add_model(CLI::App& app) {
  auto* m = app.add_subcommand("model", "Workpiece models: create one from photos of its face");
  m->group("Vision");
  m->require_subcommand(1);
  auto args = std::make_shared<ModelArgs>();
  auto* c = m->add_subcommand("create", "build a workpiece model from reference views of its face");
  c->add_option("images", args->images,
                "reference images of the face (fronto-parallel, or at an angle with --corners)");
  c->add_option("-o,--out", args->out, "model YAML to write")->required();
  c->add_option("--width", args->width,
                "face width along the image columns with its unit (mm, cm or m), e.g. 90mm");
  c->add_option("--height", args->height,
                "face height along the image rows with its unit (mm, cm or m), e.g. 60mm");
  c->add_option(
      "--thickness", args->thickness,
      "extent behind the face with its unit (mm, cm or m; 0 for a flat part), the object origin "
      "at its middle");
  c->add_option("--crop", args->crop, "x,y,w,h of the face in every image (px)");
  c->add_option("--mask", args->mask, "8-bit mask image (non-zero = face)");
  c->add_option("--corners", args->corners,
                "x,y of the face's top-left, top-right, bottom-right, bottom-left corners in every "
                "image (px): the face photographed at an angle, rectified onto its size");
  c->add_option("--detector", args->detector, "surf, sift, orb, brisk, akaze");
  c->add_option("--descriptor", args->descriptor, "freak, surf, sift, orb, brisk, akaze");
  c->add_option("--grasp-xyz", args->grasp_xyz, "grasp origin in the object frame (m)");
  c->add_option("--grasp-rpy", args->grasp_rpy, "grasp roll,pitch,yaw in the object frame (deg)");
  c->add_option("--tilts", args->tilts,
                "simulated view tilts, deg off the face normal, comma-separated, or none "
                "(default 35,55,70)");
  c->add_option("--max-view-angle", args->max_view_angle,
                "the steepest view of the face the cell has (deg): the tilts it needs");
  c->add_option("--calibration", args->calibration,
                "stereo calibration: with --handeye, the tilts for the steepest view the left "
                "camera has of a part lying on the robot base's XY plane");
  c->add_option("--handeye", args->handeye, "hand-eye file (T_base_cam), with --calibration");
  c->add_option("--max-depth", args->max_depth,
                "with --calibration: the farthest depth located, with its unit (default the "
                "locate depth range's, 1.2m); the table beyond it does not count");
  c->add_option("--scales", args->scales,
                "every view also resampled by these, in (0, 1], comma-separated (default "
                "1,0.6,0.36)");
  c->add_flag("--sim-part", args->sim_part, "the simulator's default workpiece (no image needed)");
  c->add_option("--texture", args->texture, "texture of the simulated part");
  c->add_flag("--json", args->json, "JSON output");
  c->callback([args] { run(*args); });
}

}  // namespace

SG_CLI_COMMAND(model, add_model);
