// Accuracy of `locate` on generated scenes against ground truth, for several detector/descriptor
// pairs on the same scenes (see README.md). Prints a table, or JSON with --json.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "locate/locator.hpp"
#include "sim/default_rig.hpp"
#include "sim/locate_score.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"
#include "sim/workpiece_reference.hpp"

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
  std::map<std::string, int> reasons;
};

Method parse_method(const std::string& s) {
  const auto u = s.find('_');
  const std::string a = s.substr(0, u), b = u == std::string::npos ? a : s.substr(u + 1);
  const auto d = sg::features::parse_detector(a);
  const auto e = sg::features::parse_descriptor(b);
  if (!d || !e)
    throw std::invalid_argument("unknown method '" + s + "' (e.g. surf_freak, orb, sift)");
  return {s, *d, *e};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"locate accuracy on generated scenes (ground truth from the simulator)"};
  int scenes = 50, empty = 20, supersample = 2, every_pair = 5;
  uint64_t seed = 7000;
  double zmin = 0.5, zmax = 0.8;
  std::string methods = "surf_freak,orb,sift";
  bool json = false, verbose = false;
  sg::locate::LocateOptions lo;
  app.add_option("--scenes", scenes, "scenes with the workpiece");
  app.add_option("--empty", empty, "scenes without it (false detections)");
  app.add_option("--seed", seed, "first scene seed");
  app.add_option("--two-every", every_pair, "every N-th scene holds two instances (0: never)");
  app.add_option("--supersample", supersample, "renderer rays per pixel side");
  app.add_option("--min-distance", zmin, "camera to workpiece (m)");
  app.add_option("--max-distance", zmax, "camera to workpiece (m)");
  app.add_option("--methods", methods, "comma list: surf_freak, orb, sift, surf_surf, ...");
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
  app.add_flag("--json", json, "JSON output");
  app.add_flag("--verbose", verbose, "one line per scene on stderr");
  CLI11_PARSE(app, argc, argv);

  lo.extractor.surf.hessian_threshold = hessian;
  std::vector<Method> ms;
  std::stringstream ss(methods);
  for (std::string m; std::getline(ss, m, ',');) ms.push_back(parse_method(m));
  const sg::calib::StereoCalibration rig = sg::sim::default_rig();
  auto tex = std::make_shared<const sg::sim::TextureSet>();
  const sg::sim::StereoRenderer renderer(rig, tex);
  const sg::sim::WorkpieceSpec part;
  std::vector<sg::locate::Locator> locators;
  for (const auto& m : ms) {
    sg::locate::ModelSpec spec = sg::sim::sim_model_spec(part);
    spec.detector = m.det;
    spec.descriptor = m.des;
    spec.extractor = lo.extractor;
    locators.emplace_back(sg::sim::build_sim_model(tex, part, spec), rig, cv::Affine3d::Identity(),
                          lo);
  }
  std::vector<Tally> tally(ms.size());
  for (int i = 0; i < scenes + empty; ++i) {
    sg::sim::SceneOptions so;
    so.min_distance = zmin;
    so.max_distance = zmax;
    const bool is_empty = i >= scenes;
    if (is_empty)
      so.workpieces.clear();
    else if (every_pair > 0 && i % every_pair == every_pair - 1)
      so.workpieces = {part, part};
    const uint64_t s = seed + static_cast<uint64_t>(i);
    const sg::sim::SimScene scene = sg::sim::generate_scene(rig, *tex, so, s);
    const sg::sim::RenderedPair pair = renderer.render(scene, 0, supersample);
    for (size_t k = 0; k < ms.size(); ++k) {
      const sg::locate::LocateResult r = locators[k].locate(pair.left, pair.right);
      const sg::sim::SceneScore sc = sg::sim::score_scene(r, scene);
      Tally& t = tally[k];
      t.ms += r.timings_ms.total;
      if (is_empty) {
        ++t.empty_scenes;
        t.false_in_empty += sc.false_detections;
      } else {
        ++t.scenes;
        t.false_in_scenes += sc.false_detections;
      }
      if (!r.found) ++t.reasons[sg::locate::to_string(r.reason)];
      t.workpieces += sc.workpieces;
      t.detected += sc.detected;
      for (const auto& e : sc.errors) {
        t.pos_sq += e.position_m * e.position_m;
        t.rot_sq += e.rotation_rad * e.rotation_rad;
        t.pos_max = std::max(t.pos_max, e.position_m);
        t.rot_max = std::max(t.rot_max, e.rotation_rad);
      }
      if (verbose) {
        std::fprintf(stderr, "scene %llu %-10s parts %d found %d false %d",
                     static_cast<unsigned long long>(s), ms[k].name.c_str(), sc.workpieces,
                     sc.detected, sc.false_detections);
        for (const auto& e : sc.errors)
          std::fprintf(stderr, "  [%.2f mm %.3f deg]", e.position_m * 1e3,
                       e.rotation_rad * 180 / CV_PI);
        if (!r.found) std::fprintf(stderr, "  reason %s", sg::locate::to_string(r.reason));
        for (const auto& in : r.instances)
          std::fprintf(stderr, "  sigma %.2f mm %.3f deg", cv::norm(in.sigma_position) * 1e3,
                       cv::norm(in.sigma_rotation) * 180 / CV_PI);
        const auto& tm = r.timings_ms;
        std::fprintf(stderr,
                     "  feat %d match %d  ms: rect %.1f feat %.1f match %.1f H %.1f st %.1f c %.1f "
                     "pose %.1f align %.1f total %.1f\n",
                     r.features, r.matches, tm.rectify, tm.features, tm.match, tm.homography,
                     tm.stereo, tm.centre, tm.pose, tm.align, tm.total);
        for (const auto& why : r.rejected) std::fprintf(stderr, "    rejected %s\n", why.c_str());
      }
    }
  }
  nlohmann::json out = nlohmann::json::array();
  if (!json)
    std::printf("%-12s %9s %9s %13s %13s %9s %9s %9s\n", "method", "detected", "rate", "pos RMS mm",
                "rot RMS deg", "false/0", "false/wp", "ms/pair");
  for (size_t k = 0; k < ms.size(); ++k) {
    const Tally& t = tally[k];
    const double n = std::max(1, t.detected);
    const double pos = std::sqrt(t.pos_sq / n) * 1e3, rot = std::sqrt(t.rot_sq / n) * 180 / CV_PI;
    const double rate = t.workpieces ? 100.0 * t.detected / t.workpieces : 0;
    const double per = t.ms / std::max(1, t.scenes + t.empty_scenes);
    if (json) {
      out.push_back({{"method", ms[k].name},
                     {"scenes", t.scenes},
                     {"empty_scenes", t.empty_scenes},
                     {"workpieces", t.workpieces},
                     {"detected", t.detected},
                     {"detection_rate", rate / 100},
                     {"position_rms_m", pos / 1e3},
                     {"position_max_m", t.pos_max},
                     {"orientation_rms_deg", rot},
                     {"orientation_max_deg", t.rot_max * 180 / CV_PI},
                     {"false_detections_empty", t.false_in_empty},
                     {"false_detections_with_workpiece", t.false_in_scenes},
                     {"reasons_not_found", t.reasons},
                     {"mean_locate_ms", per}});
    } else {
      std::printf("%-12s %4d/%-4d %8.1f%% %13.3f %13.3f %9d %9d %9.2f\n", ms[k].name.c_str(),
                  t.detected, t.workpieces, rate, pos, rot, t.false_in_empty, t.false_in_scenes,
                  per);
    }
  }
  if (json) std::cout << out.dump(2) << "\n";
  return 0;
}
