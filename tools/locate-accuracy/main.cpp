// Accuracy of `locate` on generated scenes against ground truth, for several detector/descriptor
// pairs on the same scenes (see README.md). Prints a table, or JSON with --json.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "calib/calibrate_stereo.hpp"
#include "generated_hand_eye.hpp"
#include "locate/locate_option_table.hpp"
#include "locate/locator.hpp"
#include "locate/outline_quads.hpp"
#include "scene_pool.hpp"
#include "seed_sets.hpp"
#include "sim/calibration_error.hpp"
#include "sim/chessboard_views.hpp"
#include "sim/default_rig.hpp"
#include "sim/locate_score.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"
#include "sim/workpiece_photo.hpp"
#include "sim/workpiece_reference.hpp"
#include "stereo/rectifier.hpp"
#include "stereo/triangulate.hpp"

namespace {

struct Method {
  std::string name;
  sg::features::Detector det;
  sg::features::Descriptor des;
};

struct Tally {
  int scenes = 0, empty_scenes = 0, workpieces = 0, detected = 0, false_in_empty = 0,
      false_in_scenes = 0;
  double pos_sq = 0, rot_sq = 0, pos_max = 0, rot_max = 0, ms = 0;
  // The same detections in the robot base frame: the pose the arm is sent.
  double base_pos_sq = 0, base_rot_sq = 0, base_pos_max = 0, base_rot_max = 0;
  std::map<std::string, int> reasons;
  std::vector<double> pos_ratio, rot_ratio;  // |error| / |sigma| of each detection
};

// --track: the pair after each detection, with the parts moved, located by Locator::track from
// all the detection's instances.
struct TrackTally {
  int attempts = 0, tracked = 0, from_last_pose = 0, false_poses = 0;
  int parts = 0, parts_tracked = 0;  // the parts found in the first pair; of them in the next
  int errors = 0;                    // poses in the RMS (every part tracked)
  double pos_sq = 0, rot_sq = 0, pos_max = 0, rot_max = 0, ms = 0, ms_last_pose = 0;
};

// Every workpiece of `scene` slid on the table by up to shift_m (a random direction in the
// table's plane) and turned by up to turn_deg about its face's normal (uniform in +-turn_deg),
// drawn from `seed`: what a part does between two pairs at camera rate.
sg::sim::SimScene moved_scene(sg::sim::SimScene scene, uint64_t seed, double shift_m,
                              double turn_deg) {
  cv::RNG rng(seed ^ 0x7ac4u);
  // A part slides on the table: its shift lies in the table's plane (a shift along its normal
  // would lift it off the table or sink it into it).
  const cv::Matx33d Rt = scene.T_cam_table.rotation();
  const cv::Vec3d up(Rt(0, 2), Rt(1, 2), Rt(2, 2));
  for (sg::sim::SimObject& o : scene.objects) {
    if (!o.workpiece) continue;
    cv::Vec3d d(rng.gaussian(1), rng.gaussian(1), rng.gaussian(1));
    d -= d.dot(up) * up;
    d *= shift_m * rng.uniform(0.0, 1.0) / std::max(1e-9, cv::norm(d));
    const double turn = rng.uniform(-turn_deg, turn_deg) * CV_PI / 180;
    o.T_cam_obj = cv::Affine3d(cv::Matx33d::eye(), d) * o.T_cam_obj *
                  cv::Affine3d(cv::Vec3d(0, 0, turn), cv::Vec3d(0, 0, 0));
  }
  return scene;
}

// The scene's parts' face outlines in the raw left image, through the true rig.
std::vector<std::vector<cv::Point2f>> true_outlines(const sg::locate::WorkpieceModel& model,
                                                    const sg::sim::SimScene& scene,
                                                    const sg::calib::StereoCalibration& rig) {
  std::vector<std::vector<cv::Point2f>> out;
  const std::vector<cv::Point3f> corners = model.face_corners();
  for (const auto& o : scene.objects) {
    if (!o.workpiece) continue;
    std::vector<cv::Point2f> px;
    cv::Vec3d rvec;
    cv::Rodrigues(o.T_cam_obj.rotation(), rvec);
    cv::projectPoints(corners, rvec, o.T_cam_obj.translation(), rig.K1, rig.D1, px);
    out.push_back(px);
  }
  return out;
}

// Where a candidate was proposed against the nearest part's true outline: its corners' largest
// distance, as a fraction of the part's size in the image, for the corners in the model's order
// (`direct`) and for the best of the three other cyclic orders (`turned`: the face proposed
// turned by 90-270 deg).
struct OutlineOff {
  double direct = 1e9, turned = 1e9;
  double best() const { return std::min(direct, turned); }
};
OutlineOff outline_off(const std::vector<cv::Point2f>& proposed,
                       const std::vector<std::vector<cv::Point2f>>& truths) {
  OutlineOff off;
  if (proposed.size() != 4) return off;
  for (const auto& t : truths) {
    const double size = std::sqrt(std::max(1.0, std::abs(cv::contourArea(t))));
    for (size_t shift = 0; shift < 4; ++shift) {
      double d = 0;
      for (size_t i = 0; i < 4; ++i)
        d = std::max(d, static_cast<double>(cv::norm(proposed[(i + shift) % 4] - t[i])));
      double& slot = shift == 0 ? off.direct : off.turned;
      slot = std::min(slot, d / size);
    }
  }
  return off;
}
std::string outline_vs_truth(const std::vector<cv::Point2f>& proposed,
                             const std::vector<std::vector<cv::Point2f>>& truths) {
  if (proposed.size() != 4 || truths.empty()) return "no outline";
  const OutlineOff off = outline_off(proposed, truths);
  char buf[80];
  std::snprintf(buf, sizeof buf, "%.2f x size off the part, turned %.2f", off.direct, off.turned);
  return buf;
}

// The outline stage on a missed scene: the raw quadrilaterals' nearest to the part (any corner
// order), and the rank of the first ranked candidate near it when every candidate is kept.
std::string outline_diagnosis(const sg::locate::Locator& loc,
                              const sg::calib::StereoCalibration& rig, const cv::Mat& left_raw,
                              const std::vector<std::vector<cv::Point2f>>& truths) {
  const sg::stereo::Rectifier rect(rig);
  const sg::stereo::RectifiedRig cam(rig);
  const cv::Mat left = rect.rectify_grey(sg::stereo::Rectifier::Camera::left, left_raw);
  std::vector<std::vector<cv::Point2f>> truths_rect;
  for (const auto& t : truths) truths_rect.push_back(rect.rectify_left_points(t));
  const sg::locate::LocateOptions& lo = loc.options();
  sg::locate::OutlineOptions oo = lo.outline;
  cv::Mat smooth;
  cv::GaussianBlur(left, smooth, {0, 0}, oo.blur_sigma);
  const cv::Matx33d K(cam.focal(), 0, cam.cx(), 0, cam.focal(), cam.cy(), 0, 0, 1);
  const std::vector<sg::locate::Quad> quads = sg::locate::outline_quads(
      smooth, K, loc.model().face_width, loc.model().face_height, lo.recognise.min_side_px, oo);
  double best = 1e9;
  for (const auto& q : quads) best = std::min(best, outline_off(q, truths_rect).best());
  oo.max_candidates = 1000;
  const double max_face = sg::locate::largest_face_px(loc.model(), cam.focal(), lo.z_min);
  const std::vector<sg::locate::Detection> dets =
      sg::locate::outline_candidates(loc.model(), left, cv::Rect(0, 0, left.cols, left.rows), cam,
                                     lo.z_min, lo.z_max, lo.recognise.min_side_px, max_face, oo);
  int rank = -1;
  for (size_t i = 0; i < dets.size() && rank < 0; ++i)
    if (outline_off(dets[i].outline, truths_rect).direct < 0.35) rank = static_cast<int>(i) + 1;
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "%zu raw quads, the nearest %.2f x size off; %zu candidates, the first near the "
                "part ranked %d (kept: %d)",
                quads.size(), best, dets.size(), rank, lo.outline.max_candidates);
  return buf;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

Method parse_method(const std::string& s) {
  const auto u = s.find('_');
  const std::string a = s.substr(0, u), b = u == std::string::npos ? a : s.substr(u + 1);
  const auto d = sg::features::parse_detector(a);
  const auto e = sg::features::parse_descriptor(b);
  if (!d || !e)
    throw std::invalid_argument("unknown method '" + s + "' (e.g. surf_freak, orb, sift)");
  return {s, *d, *e};
}

// The calibration the locators use: the true rig, or `stereograsp calibrate`'s code on 20
// generated views of an 11 x 8 inner-corner, 30 mm chessboard at 0.4-1.0 m, tilted up to 45 deg,
// anywhere in the image (docs/calibration.md), k3 fixed, the intrinsics refined with the pair.
// Prints on stderr what the generated calibration costs against the true rig at 0.4-1.2 m.
sg::calib::StereoCalibration locator_calibration(const std::string& which,
                                                 const sg::sim::StereoRenderer& renderer,
                                                 uint64_t seed) {
  if (which == "true") return sg::sim::default_rig();
  if (which != "generated")
    throw std::invalid_argument("--calibration: '" + which + "' is neither true nor generated");
  sg::sim::BoardSpec board;
  board.inner_cols = 11;
  board.inner_rows = 8;
  board.square_m = 0.03;
  sg::sim::BoardViewOptions vo;
  vo.min_distance = 0.4;
  vo.max_distance = 1.0;
  vo.max_tilt_deg = 45;
  std::vector<cv::Mat> l, r;
  for (const auto& v : sg::sim::generate_board_views(renderer, board, 20, seed, vo)) {
    l.push_back(v.left);
    r.push_back(v.right);
  }
  sg::calib::CalibrateOptions o;
  o.board = sg::calib::Board{sg::calib::BoardKind::chessboard,
                             board.inner_cols,
                             board.inner_rows,
                             board.square_m,
                             0.0,
                             ""};
  o.drop_outliers = true;
  o.camera_flags = cv::CALIB_FIX_K3;
  o.refine_intrinsics = true;
  const sg::calib::CalibrationReport rep = sg::calib::calibrate_stereo(l, r, {}, {}, o);
  std::fprintf(stderr, "calibration from %d generated board views: stereo RMS %.3f px\n",
               rep.views_used, rep.calib.rms_stereo);
  const std::vector<double> depths{0.4, 0.8, 1.2};
  std::fprintf(stderr, "  %-22s %-36s position RMS at 0.4 / 0.8 / 1.2 m (mm)\n", "against the rig",
               "estimate - truth");
  for (const auto& p : sg::sim::calibration_error_parts(rep.calib, renderer.calibration(), depths))
    std::fprintf(stderr, "  %-22s %-36s %6.3f %6.3f %6.3f\n", p.group.c_str(), p.difference.c_str(),
                 p.error_m[0] * 1e3, p.error_m[1] * 1e3, p.error_m[2] * 1e3);
  return rep.calib;
}

// The locators' hand-eye: the true one, or `stereograsp handeye`'s code on generated arm poses
// (generated_hand_eye.hpp) with the locators' calibration. Prints on stderr what the generated
// one costs against the truth.
sg::tools::GeneratedHandEye locator_hand_eye(const std::string& which,
                                             const sg::sim::StereoRenderer& renderer,
                                             const sg::calib::StereoCalibration& calibration,
                                             const cv::Affine3d& truth, uint64_t seed, int views) {
  sg::tools::GeneratedHandEye he;
  if (which == "true") {
    he.T_base_cam = truth;
    return he;
  }
  if (which != "generated")
    throw std::invalid_argument("--handeye: '" + which + "' is neither true nor generated");
  he = sg::tools::generated_hand_eye(renderer, calibration, truth, seed, views);
  const sg::calib::HandEyeSolution& b = he.result.chosen();
  std::fprintf(
      stderr,
      "hand-eye from %d generated arm poses: kept %s, residual %.3f mm %.3f deg; against "
      "the truth %.3f mm %.4f deg, at 0.4 / 0.8 / 1.2 m on the axis %.3f / %.3f / %.3f mm\n",
      he.views, b.method.c_str(), b.rms_mm, b.rms_deg, he.error_position_m * 1e3,
      he.error_rotation_rad * 180 / CV_PI,
      sg::tools::hand_eye_error_at(he.T_base_cam, truth, 0.4) * 1e3,
      sg::tools::hand_eye_error_at(he.T_base_cam, truth, 0.8) * 1e3,
      sg::tools::hand_eye_error_at(he.T_base_cam, truth, 1.2) * 1e3);
  return he;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"locate accuracy on generated scenes (ground truth from the simulator)"};
  int scenes = 50, empty = 20, supersample = 2, every_pair = 5;
  uint64_t seed = 0;
  double zmin = 0.5, zmax = 0.8;
  std::string set = "tuning", pool_name = "classic", calibration = "true", model_source, handeye;
  int handeye_views = 15;
  std::string methods = "surf_freak,orb,sift";
  bool json = false, verbose = false, plain_light = false;
  sg::locate::LocateOptions lo;
  app.add_option("--scenes", scenes, "scenes with the workpiece");
  app.add_option("--empty", empty, "scenes without it (false detections)");
  app.add_option("--set", set, "seed set: tuning (7000-9999) or report (50000-59999, held out)");
  app.add_option("--seed", seed, "first scene seed, inside the set (default: the set's first)");
  app.add_option("--pool", pool_name, "scenes: classic (one part, 90 x 60 mm) or varied");
  app.add_option("--calibration", calibration,
                 "the locators' calibration: true (the rig) or generated (calibrated on board "
                 "views)");
  app.add_option("--handeye", handeye,
                 "the locators' hand-eye: true (the cell's) or generated (`stereograsp handeye` "
                 "on generated arm poses with the locators' calibration; default with "
                 "--calibration generated)");
  app.add_option("--handeye-views", handeye_views, "arm poses of the generated hand-eye");
  app.add_option("--model", model_source,
                 "the model: photo (the part photographed at 20-35 deg under the scene's light, "
                 "rectified from its corners; default with the varied pool) or texture (the "
                 "renderer's fronto-parallel view; default with the classic pool)");
  app.add_option("--two-every", every_pair, "every N-th scene holds two instances (0: never)");
  double lean_deg = 0;
  app.add_option("--lean-deg", lean_deg,
                 "the parts propped on one edge, leaning by this (deg; 0: lying flat)")
      ->check(CLI::Range(0.0, 45.0));
  app.add_option("--supersample", supersample, "renderer rays per pixel side");
  app.add_option("--min-distance", zmin, "camera to workpiece (m)");
  app.add_option("--max-distance", zmax, "camera to workpiece (m)");
  app.add_option("--methods", methods, "comma list: surf_freak, orb, sift, surf_surf, ...")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--ratio", lo.recognise.ratio, "Lowe's ratio test");
  app.add_option("--min-votes", lo.recognise.min_votes, "Hough votes of a candidate");
  app.add_option("--min-inliers", lo.recognise.min_inliers, "homography inliers of an instance");
  app.add_option("--min-correlation", lo.align.min_correlation, "ECC correlation of the face");
  app.add_option("--ecc-iterations", lo.align.max_iterations, "ECC iterations");
  app.add_option("--ecc-epsilon", lo.align.epsilon, "ECC stop on correlation gain");
  app.add_option("--max-clusters", lo.recognise.max_clusters, "Hough candidates tried");
  app.add_option("--max-lr-disagreement", lo.max_lr_disagreement_px,
                 "left-right aligned faces' misfit to one rigid pose (px)");
  app.add_option("--max-fallback-rms", lo.max_fallback_rms_px,
                 "left face + stereo points fallback residual (px)");
  app.add_option("--upsample", lo.upsample, "left image resampled before features (1: off)");
  float hessian = lo.extractor.surf.hessian_threshold;
  app.add_option("--hessian", hessian, "SURF Hessian threshold (model and scenes)");
  double model_min_px = 0;
  app.add_option("--model-min-px", model_min_px,
                 "the model's reference view: at least this many px across the face's shorter "
                 "side (and 1500 px/m)");
  std::vector<double> model_tilts;
  app.add_option("--model-tilts", model_tilts,
                 "the model's simulated view tilts (deg; default: the model spec's)")
      ->delimiter(',');
  std::vector<double> model_scales;
  app.add_option("--model-scales", model_scales,
                 "each model view also resampled by these (default: the model spec's)")
      ->delimiter(',');
  int model_directions = 0;
  app.add_option("--model-directions", model_directions,
                 "tilt directions per simulated tilt (default: the model spec's)");
  std::vector<std::string> kv_options;
  app.add_option("--option", kv_options,
                 "KEY=VALUE, any locate option by its cell.yaml key (SI, lengths in metres)");
  app.add_flag("--plain-light", plain_light,
               "varied pool without shadows and highlight (to see what they cost)");
  bool track = false;
  double track_shift_mm = 5, track_turn_deg = 3;
  app.add_flag("--track", track,
               "also the pair after each detection, the part moved, by Locator::track from it "
               "(the daemon's tracking): a 'track' row per method");
  app.add_option("--track-shift-mm", track_shift_mm,
                 "--track: the part slides on the table up to this far");
  app.add_option("--track-turn-deg", track_turn_deg,
                 "--track: and turns up to this about its face's normal");
  app.add_flag("--json", json, "JSON output");
  app.add_flag("--verbose", verbose, "one line per scene on stderr");
  bool diagnose_outlines = false;
  app.add_flag("--diagnose-outlines", diagnose_outlines,
               "--verbose, a scene where the part was missed: how near the truth the outline "
               "stage's raw quadrilaterals and its ranked candidates (all of them) come");
  std::string dump_dir;
  app.add_option("--dump", dump_dir,
                 "write each scene's raw pair (SEED_left.png, SEED_right.png) and, with photo "
                 "models, the face's photo (SEED_face.png) into this existing directory");
  CLI11_PARSE(app, argc, argv);
  if (pool_name != "classic" && pool_name != "varied") {
    std::fprintf(stderr, "--pool: '%s' is neither classic nor varied\n", pool_name.c_str());
    return 2;
  }
  const sg::tools::Pool pool =
      pool_name == "varied" ? sg::tools::Pool::varied : sg::tools::Pool::classic;
  if (model_source.empty()) model_source = pool == sg::tools::Pool::varied ? "photo" : "texture";
  if (model_source != "photo" && model_source != "texture") {
    std::fprintf(stderr, "--model: '%s' is neither photo nor texture\n", model_source.c_str());
    return 2;
  }
  const bool photo_model = model_source == "photo";
  if (handeye.empty()) handeye = calibration == "generated" ? "generated" : "true";
  if (handeye != "true" && handeye != "generated") {
    std::fprintf(stderr, "--handeye: '%s' is neither true nor generated\n", handeye.c_str());
    return 2;
  }
  try {
    const uint64_t n = static_cast<uint64_t>(std::max(1, scenes + empty));
    if (!seed) seed = sg::tools::seed_set_first(set);
    sg::tools::seed_set(set, seed, n);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }

  lo.extractor.surf.hessian_threshold = hessian;
  // The pool's distance is the camera's to the part's centre along the ray: off the optical axis
  // (up to 33 deg at the image corners) and with the face nearer than the centre, a part drawn at
  // --min-distance lies up to 20 % nearer in depth. The locators' depth range covers that (a
  // --option z_min_m=... still overrides).
  lo.z_min = std::min(lo.z_min, 0.8 * zmin);
  try {
    for (const std::string& kv : kv_options) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos) throw std::invalid_argument(kv + ": expected KEY=VALUE");
      sg::locate::set_locate_option(lo, kv.substr(0, eq), std::stod(kv.substr(eq + 1)));
    }
    sg::locate::check_locate_options(lo);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "--option: %s\n", e.what());
    return 2;
  }
  std::vector<Method> ms;
  std::stringstream ss(methods);
  for (std::string m; std::getline(ss, m, ',');) ms.push_back(parse_method(m));
  const sg::calib::StereoCalibration truth = sg::sim::default_rig();
  auto tex = std::make_shared<const sg::sim::TextureSet>();
  const sg::sim::StereoRenderer renderer(truth, tex);
  const sg::calib::StereoCalibration rig = locator_calibration(calibration, renderer, seed);
  const cv::Affine3d T_base_cam_true = sg::tools::true_base_cam();
  sg::tools::GeneratedHandEye he;
  try {
    he = locator_hand_eye(handeye, renderer, rig, T_base_cam_true, seed, handeye_views);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  // One locator per method and part (texture and size), made when first needed; with photo
  // models one per method and scene (the part is photographed under that scene's light).
  std::map<std::string, std::unique_ptr<sg::locate::Locator>> locators;
  std::map<uint64_t, sg::locate::ReferenceView> photos;  // one photo per scene, for every method
  auto locator = [&](size_t k, const sg::sim::WorkpieceSpec& part,
                     const sg::sim::SimScene& scene) -> sg::locate::Locator& {
    char key[200];
    std::snprintf(key, sizeof key, "%zu %s %.4f %.4f %.4f %llu", k, part.texture.c_str(),
                  part.size[0], part.size[1], part.size[2],
                  photo_model ? static_cast<unsigned long long>(scene.seed) : 0ull);
    auto& slot = locators[key];
    if (!slot) {
      sg::locate::ModelSpec spec = sg::sim::sim_model_spec(part);
      spec.detector = ms[k].det;
      spec.descriptor = ms[k].des;
      spec.extractor = lo.extractor;
      if (!model_tilts.empty()) spec.tilts_deg = model_tilts;
      if (!model_scales.empty()) spec.scales = model_scales;
      if (model_directions > 0) spec.tilt_directions = model_directions;
      // The reference view at 1500 px/m (what the model's views are made for), at least
      // --model-min-px across the face's shorter side; twice as fine when that gives too few
      // keypoints (a small face).
      const double px_per_m = std::max(1500.0, model_min_px / part.size[1]);
      sg::locate::WorkpieceModel model;
      try {
        if (photo_model) {
          if (!photos.count(scene.seed))
            photos[scene.seed] = sg::sim::photo_reference_view(tex, part, scene, scene.seed);
          if (!dump_dir.empty()) {
            const sg::locate::ReferenceView& v = photos.at(scene.seed);
            cv::imwrite(dump_dir + "/" + std::to_string(scene.seed) + "_face.png",
                        v.crop.empty() ? v.image : v.image(v.crop));
          }
          model = sg::locate::build_model({photos.at(scene.seed)}, spec);
        } else {
          model = sg::sim::build_sim_model(tex, part, spec, px_per_m);
        }
      } catch (const std::invalid_argument&) {
        if (photo_model) throw;  // a photo has the resolution it has
        model = sg::sim::build_sim_model(tex, part, spec, 2 * px_per_m);
      }
      slot = std::make_unique<sg::locate::Locator>(std::move(model), rig, he.T_base_cam, lo);
    }
    return *slot;
  };
  // A detection's error in the robot base frame: through the locators' hand-eye against the
  // truth through the true one.
  auto base_error = [&](const sg::sim::PoseError& e, const sg::locate::LocateResult& r,
                        const sg::sim::SimScene& scene) {
    return sg::sim::pose_error(
        r.instances[static_cast<size_t>(e.instance)].T_base_obj,
        T_base_cam_true * scene.objects[static_cast<size_t>(e.object)].T_cam_obj);
  };
  const std::vector<std::string> groups{"all", "near", "far_small", "no_model"};
  std::vector<std::map<std::string, Tally>> tally(ms.size());
  std::vector<TrackTally> tracks(ms.size());
  int skipped = 0;
  for (int i = 0; i < scenes + empty; ++i) {
    const bool is_empty = i >= scenes;
    const uint64_t s = seed + static_cast<uint64_t>(i);
    const bool two = !is_empty && every_pair > 0 && i % every_pair == every_pair - 1;
    sg::tools::PoolScene ps = sg::tools::draw_scene(pool, s, two, zmin, zmax, tex->names());
    if (is_empty) ps.options.workpieces.clear();
    ps.options.workpiece_lean_deg = lean_deg;
    if (plain_light) {
      ps.options.cast_shadows = false;
      ps.options.min_specular = ps.options.max_specular = 0;
    }
    sg::sim::SimScene scene;
    try {
      scene = sg::sim::generate_scene(truth, *tex, ps.options, s);
    } catch (const std::runtime_error&) {
      ++skipped;  // no free place for the part(s) with this seed
      continue;
    }
    const sg::sim::RenderedPair pair = renderer.render(scene, 0, supersample);
    if (!dump_dir.empty()) {
      const std::string base = dump_dir + "/" + std::to_string(s);
      if (!cv::imwrite(base + "_left.png", pair.left) ||
          !cv::imwrite(base + "_right.png", pair.right)) {
        std::fprintf(stderr, "--dump: cannot write %s_left.png\n", base.c_str());
        return 1;
      }
    }
    for (size_t k = 0; k < ms.size(); ++k) {
      sg::locate::Locator* loc = nullptr;
      try {
        loc = &locator(k, ps.part, scene);
      } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "scene %llu %s: no model (%s)\n", static_cast<unsigned long long>(s),
                     ms[k].name.c_str(), e.what());
        ++tally[k]["no_model"].scenes;
        continue;
      }
      // A locate that throws is a miss counted as `exception` (and said on stderr), not the end
      // of the run.
      sg::locate::LocateResult r;
      std::string why_not = "exception";
      try {
        r = loc->locate(pair.left, pair.right);
        why_not = sg::locate::to_string(r.reason);
      } catch (const std::exception& e) {
        r = sg::locate::LocateResult{};
        std::fprintf(stderr, "scene %llu %s: locate threw: %s\n",
                     static_cast<unsigned long long>(s), ms[k].name.c_str(), e.what());
      }
      const sg::sim::SceneScore sc = sg::sim::score_scene(r, scene);
      for (const std::string& g : {std::string("all"), ps.group}) {
        Tally& t = tally[k][g];
        t.ms += r.timings_ms.total;
        if (is_empty) {
          ++t.empty_scenes;
          t.false_in_empty += sc.false_detections;
        } else {
          ++t.scenes;
          t.false_in_scenes += sc.false_detections;
        }
        if (!r.found) ++t.reasons[why_not];
        t.workpieces += sc.workpieces;
        t.detected += sc.detected;
        for (const auto& e : sc.errors) {
          t.pos_sq += e.position_m * e.position_m;
          t.rot_sq += e.rotation_rad * e.rotation_rad;
          t.pos_max = std::max(t.pos_max, e.position_m);
          t.rot_max = std::max(t.rot_max, e.rotation_rad);
          const sg::locate::Instance& in = r.instances[static_cast<size_t>(e.instance)];
          const sg::sim::PoseError eb = base_error(e, r, scene);
          t.base_pos_sq += eb.position_m * eb.position_m;
          t.base_rot_sq += eb.rotation_rad * eb.rotation_rad;
          t.base_pos_max = std::max(t.base_pos_max, eb.position_m);
          t.base_rot_max = std::max(t.base_rot_max, eb.rotation_rad);
          t.pos_ratio.push_back(e.position_m / std::max(1e-12, cv::norm(in.sigma_position)));
          t.rot_ratio.push_back(e.rotation_rad / std::max(1e-12, cv::norm(in.sigma_rotation)));
        }
        if (is_empty) break;  // an empty scene counts once, in "all"
      }
      if (track && !is_empty && r.found && sc.false_detections == 0 && sc.detected > 0) {
        // The next pair: the part moved; tracked from all instances found, as the daemon does.
        const sg::sim::SimScene next = moved_scene(scene, s, track_shift_mm * 1e-3, track_turn_deg);
        const sg::sim::RenderedPair p1 = renderer.render(next, 1, supersample);
        TrackTally& tt = tracks[k];
        ++tt.attempts;
        try {
          const sg::locate::LocateResult rt = loc->track(p1.left, p1.right, r.instances);
          const sg::sim::SceneScore st = sg::sim::score_scene(rt, next);
          tt.ms += rt.timings_ms.total;
          tt.false_poses += st.false_detections;
          tt.parts += sc.detected;
          tt.parts_tracked += std::min(st.detected, sc.detected);
          if (rt.found && st.detected > 0) {
            ++tt.tracked;
            const bool lp = rt.instances[0].found_by == "last_pose";
            if (lp) {
              ++tt.from_last_pose;
              tt.ms_last_pose += rt.timings_ms.total;
            }
            for (const sg::sim::PoseError& e : st.errors) {
              ++tt.errors;
              tt.pos_sq += e.position_m * e.position_m;
              tt.rot_sq += e.rotation_rad * e.rotation_rad;
              tt.pos_max = std::max(tt.pos_max, e.position_m);
              tt.rot_max = std::max(tt.rot_max, e.rotation_rad);
            }
          }
          if (verbose)
            std::fprintf(
                stderr, "scene %llu %-10s track: found %d (%s) false %d %.1f ms\n",
                static_cast<unsigned long long>(s), ms[k].name.c_str(), st.detected,
                rt.found ? rt.instances[0].found_by.c_str() : sg::locate::to_string(rt.reason),
                st.false_detections, rt.timings_ms.total);
          if (verbose && !rt.found)
            for (const std::string& why : rt.rejected)
              std::fprintf(stderr, "    rejected %s\n", why.c_str());
        } catch (const std::exception& e) {
          std::fprintf(stderr, "scene %llu %s: track threw: %s\n",
                       static_cast<unsigned long long>(s), ms[k].name.c_str(), e.what());
        }
      }
      if (verbose) {
        std::fprintf(stderr,
                     "scene %llu %-10s %s %s %.0fx%.0f mm %.2f m parts %d found %d false %d",
                     static_cast<unsigned long long>(s), ms[k].name.c_str(), ps.group.c_str(),
                     ps.part.texture.c_str(), ps.part.size[0] * 1e3, ps.part.size[1] * 1e3,
                     ps.distance, sc.workpieces, sc.detected, sc.false_detections);
        const auto truths = true_outlines(loc->model(), scene, truth);
        // How the (first) part is seen: its face's tilt from the line of sight and its size in
        // the image (square root of the outline's area).
        for (const auto& o : scene.objects) {
          if (!o.workpiece) continue;
          const cv::Vec3d n = o.T_cam_obj.rotation() * cv::Vec3d(0, 0, 1);
          const cv::Vec3d c = o.T_cam_obj * cv::Vec3d(0, 0, ps.part.size[2] / 2);
          const double tilt = std::acos(std::abs(n.dot(c)) / cv::norm(c)) * 180 / CV_PI;
          std::fprintf(stderr, " view %.0f deg %.0f px", tilt,
                       std::sqrt(std::abs(cv::contourArea(truths[0]))));
          break;
        }
        for (const auto& e : sc.errors) {
          const sg::sim::PoseError eb = base_error(e, r, scene);
          std::fprintf(stderr, "  [%.2f mm %.3f deg, base %.2f mm %.3f deg]", e.position_m * 1e3,
                       e.rotation_rad * 180 / CV_PI, eb.position_m * 1e3,
                       eb.rotation_rad * 180 / CV_PI);
        }
        if (!r.found) {
          std::fprintf(stderr, "  reason %s", why_not.c_str());
          // The deciding candidate's own words (the first one turned down for that reason).
          for (size_t j = 0; j < r.rejected.size() && j < r.rejected_reasons.size(); ++j)
            if (r.rejected_reasons[j] == r.reason) {
              std::fprintf(stderr, " (%s)", r.rejected[j].c_str());
              break;
            }
        }
        for (const auto& in : r.instances)
          std::fprintf(
              stderr, "  by %s sigma %.2f mm %.3f deg lr %.2f px %s%s%s outline %.3f x size off",
              in.found_by.c_str(), cv::norm(in.sigma_position) * 1e3,
              cv::norm(in.sigma_rotation) * 180 / CV_PI, in.lr_disagreement_px,
              in.pose_source.c_str(), in.joint_refined ? "+joint" : "",
              in.tilt_from_table ? "+table" : "", outline_off(in.outline_px, truths).direct);
        std::fprintf(stderr, "  feat %d match %d total %.1f ms\n", r.features, r.matches,
                     r.timings_ms.total);
        if (!r.found && diagnose_outlines)
          std::fprintf(stderr, "    outlines: %s\n",
                       outline_diagnosis(*loc, rig, pair.left, truths).c_str());
        for (size_t j = 0; j < r.rejected.size(); ++j) {
          std::fprintf(stderr, "    rejected %s", r.rejected[j].c_str());
          if (j < r.rejected_outlines.size())
            std::fprintf(stderr, " [proposed %s]",
                         outline_vs_truth(r.rejected_outlines[j], truths).c_str());
          std::fprintf(stderr, "\n");
        }
      }
    }
  }
  nlohmann::json out = nlohmann::json::array();
  if (!json) {
    std::printf(
        "set %s, seeds %llu-%llu, pool %s, calibration %s, hand-eye %s (%.3f mm %.4f deg off), "
        "model %s, %d scenes skipped (no place)\n",
        set.c_str(), static_cast<unsigned long long>(seed),
        static_cast<unsigned long long>(seed + static_cast<uint64_t>(scenes + empty) - 1),
        pool_name.c_str(), calibration.c_str(), handeye.c_str(), he.error_position_m * 1e3,
        he.error_rotation_rad * 180 / CV_PI, model_source.c_str(), skipped);
    std::printf("%-12s %-10s %9s %9s %11s %12s %12s %13s %8s %9s %8s  %-11s  %s\n", "method",
                "group", "detected", "rate", "pos RMS mm", "rot RMS deg", "base pos mm",
                "base rot deg", "false/0", "false/wp", "ms/pair", "err/sigma", "not found");
  }
  for (size_t k = 0; k < ms.size(); ++k)
    for (const std::string& g : groups) {
      if (!tally[k].count(g)) continue;
      const Tally& t = tally[k].at(g);
      const double n = std::max(1, t.detected);
      const double pos = std::sqrt(t.pos_sq / n) * 1e3, rot = std::sqrt(t.rot_sq / n) * 180 / CV_PI;
      const double base_pos = std::sqrt(t.base_pos_sq / n) * 1e3,
                   base_rot = std::sqrt(t.base_rot_sq / n) * 180 / CV_PI;
      const double rate = t.workpieces ? 100.0 * t.detected / t.workpieces : 0;
      const double per = t.ms / std::max(1, t.scenes + t.empty_scenes);
      if (json) {
        out.push_back({{"method", ms[k].name},
                       {"group", g},
                       {"set", set},
                       {"first_seed", seed},
                       {"pool", pool_name},
                       {"calibration", calibration},
                       {"handeye", handeye},
                       {"handeye_views", he.views},
                       {"handeye_method", he.views ? he.result.chosen().method : "true"},
                       {"handeye_residual_mm", he.views ? he.result.chosen().rms_mm : 0.0},
                       {"handeye_residual_deg", he.views ? he.result.chosen().rms_deg : 0.0},
                       {"handeye_error_position_m", he.error_position_m},
                       {"handeye_error_rotation_deg", he.error_rotation_rad * 180 / CV_PI},
                       {"model", model_source},
                       {"scenes", t.scenes},
                       {"empty_scenes", t.empty_scenes},
                       {"workpieces", t.workpieces},
                       {"detected", t.detected},
                       {"detection_rate", rate / 100},
                       {"position_rms_m", pos / 1e3},
                       {"position_max_m", t.pos_max},
                       {"orientation_rms_deg", rot},
                       {"orientation_max_deg", t.rot_max * 180 / CV_PI},
                       {"base_position_rms_m", base_pos / 1e3},
                       {"base_position_max_m", t.base_pos_max},
                       {"base_orientation_rms_deg", base_rot},
                       {"base_orientation_max_deg", t.base_rot_max * 180 / CV_PI},
                       {"false_detections_empty", t.false_in_empty},
                       {"false_detections_with_workpiece", t.false_in_scenes},
                       {"reasons_not_found", t.reasons},
                       {"median_error_over_sigma_position", median(t.pos_ratio)},
                       {"median_error_over_sigma_rotation", median(t.rot_ratio)},
                       {"mean_locate_ms", per}});
      } else {
        std::string why;
        for (const auto& [name, count] : t.reasons)
          why += (why.empty() ? "" : ", ") + name + " " + std::to_string(count);
        std::printf(
            "%-12s %-10s %4d/%-4d %8.1f%% %11.3f %12.3f %12.3f %13.3f %8d %9d %8.1f  %5.2f/%-5.2f  "
            "%s\n",
            ms[k].name.c_str(), g.c_str(), t.detected, t.workpieces, rate, pos, rot, base_pos,
            base_rot, t.false_in_empty, t.false_in_scenes, per, median(t.pos_ratio),
            median(t.rot_ratio), why.c_str());
      }
    }
  if (track) {
    if (!json)
      std::printf(
          "\ntracking (--track): the pair after each detection, the part slid on the table up to "
          "%g mm "
          "and turned up to %g deg\n%-12s %9s %9s %11s %12s %11s %11s %8s %9s %14s\n",
          track_shift_mm, track_turn_deg, "method", "tracked", "rate", "pos RMS mm", "rot RMS deg",
          "pos max mm", "rot max deg", "false", "ms/pair", "last_pose (ms)  parts");
    for (size_t k = 0; k < ms.size(); ++k) {
      const TrackTally& t = tracks[k];
      const double n = std::max(1, t.errors);
      const double pos = std::sqrt(t.pos_sq / n) * 1e3, rot = std::sqrt(t.rot_sq / n) * 180 / CV_PI;
      const double per = t.ms / std::max(1, t.attempts);
      const double per_lp = t.ms_last_pose / std::max(1, t.from_last_pose);
      if (json) {
        out.push_back({{"method", ms[k].name},
                       {"group", "track"},
                       {"set", set},
                       {"first_seed", seed},
                       {"track_shift_m", track_shift_mm * 1e-3},
                       {"track_turn_deg", track_turn_deg},
                       {"attempts", t.attempts},
                       {"tracked", t.tracked},
                       {"from_last_pose", t.from_last_pose},
                       {"parts", t.parts},
                       {"parts_tracked", t.parts_tracked},
                       {"false_poses", t.false_poses},
                       {"position_rms_m", pos / 1e3},
                       {"position_max_m", t.pos_max},
                       {"orientation_rms_deg", rot},
                       {"orientation_max_deg", t.rot_max * 180 / CV_PI},
                       {"mean_locate_ms", per},
                       {"mean_last_pose_ms", per_lp}});
      } else {
        std::printf(
            "%-12s %4d/%-4d %8.1f%% %11.3f %12.3f %11.3f %11.3f %8d %9.1f %5d (%.1f)  %d/%d\n",
            ms[k].name.c_str(), t.tracked, t.attempts,
            t.attempts ? 100.0 * t.tracked / t.attempts : 0.0, pos, rot, t.pos_max * 1e3,
            t.rot_max * 180 / CV_PI, t.false_poses, per, t.from_last_pose, per_lp, t.parts_tracked,
            t.parts);
      }
    }
  }
  if (json) std::cout << out.dump(2) << "\n";
  return 0;
}
