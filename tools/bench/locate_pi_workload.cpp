// sg-locate-pi-workload: the whole locate of issue 15's realistic case (realistic_scene.hpp), for
// instruction counting with callgrind and for the cost of the first call.
//
//   sg-locate-pi-workload write DIR          the case as files: model.yaml (SURF_FREAK), orb.yaml,
//                                            sift.yaml, calib.yaml, left.png, right.png
//   sg-locate-pi-workload run DIR MODEL [--track] [--moved] [--option KEY=VALUE ...]
//
// `run` loads the files (no feature extraction before the Locator exists, as in the daemon),
// builds the Locator, then calls locate three times: the first (what a daemon's first pair pays)
// and a second one in sg_locate_warm(), then in sg_locate_pair() the pair counted (whole image,
// or with --track Locator::track from the instance the first call found: the face aligned from
// its pose, and with --option track_last_pose=0 the features of its tracking region); with
// --moved the counted pair is the next one, the part moved 30 mm and turned 2 deg
// (realistic_scene.hpp: beyond the alignment's reach, within the tracking search's). callgrind:
//   --collect-atstart=no --toggle-collect=sg_locate_pair
// Each call's per-stage times (ms) are printed, and the candidates it turned down.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>

#include "calib/stereo_calibration.hpp"
#include "locate/locate_option_table.hpp"
#include "locate/locator.hpp"
#include "realistic_scene.hpp"

// The first two calls (not counted) and the counted one: two functions, so that callgrind's
// --toggle-collect=sg_locate_pair selects only the last (noipa: not folded into one).
extern "C" __attribute__((noipa)) int sg_locate_warm(sg::locate::Locator& loc, const cv::Mat& l,
                                                     const cv::Mat& r,
                                                     const sg::locate::Instance* last,
                                                     sg::locate::LocateResult* out) {
  *out = last ? loc.track(l, r, *last) : loc.locate(l, r);
  return out->found ? 1 : 0;
}
extern "C" __attribute__((noipa)) int sg_locate_pair(sg::locate::Locator& loc, const cv::Mat& l,
                                                     const cv::Mat& r,
                                                     const sg::locate::Instance* last,
                                                     sg::locate::LocateResult* out) {
  *out = last ? loc.track(l, r, *last) : loc.locate(l, r);
  return out->found ? 1 : 0;
}

namespace {

void print(const char* what, const sg::locate::LocateResult& r) {
  const auto& t = r.timings_ms;
  std::printf(
      "%s: found %d (%s), %d keypoints, %d matches; total %.1f ms: rectify %.1f features %.1f "
      "match "
      "%.1f homography %.1f stereo %.1f align %.1f centre+pose %.1f\n",
      what, r.found ? 1 : 0, r.found ? r.instances[0].found_by.c_str() : "-", r.features, r.matches,
      t.total, t.rectify, t.features, t.match, t.homography, t.stereo, t.align, t.centre + t.pose);
  for (const std::string& why : r.rejected) std::printf("  rejected %s\n", why.c_str());
}

int write_case(const std::string& dir) {
  const sg::bench::RealisticCase c;
  using D = sg::features::Detector;
  using E = sg::features::Descriptor;
  sg::locate::save_model(dir + "/model.yaml", c.model(D::surf, E::freak));
  sg::locate::save_model(dir + "/orb.yaml", c.model(D::orb, E::orb));
  sg::locate::save_model(dir + "/sift.yaml", c.model(D::sift, E::sift));
  sg::calib::save_stereo_calibration(dir + "/calib.yaml", c.rig);
  cv::imwrite(dir + "/left.png", c.pair.left);
  cv::imwrite(dir + "/right.png", c.pair.right);
  cv::imwrite(dir + "/moved_left.png", c.moved.left);
  cv::imwrite(dir + "/moved_right.png", c.moved.right);
  cv::imwrite(dir + "/photo.png", c.photo.image);
  std::printf(
      "wrote %s/{model,orb,sift,calib}.yaml, {,moved_}left.png, {,moved_}right.png, photo.png\n",
      dir.c_str());
  return 0;
}

int run(int argc, char** argv) {
  const std::string dir = argv[2], model_file = argv[3];
  bool track = false, moved = false;
  sg::locate::LocateOptions opt;
  for (int i = 4; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--track") {
      track = true;
    } else if (a == "--moved") {
      moved = true;
    } else if (a == "--option" && i + 1 < argc) {
      const std::string kv = argv[++i];
      const auto eq = kv.find('=');
      if (eq == std::string::npos) throw std::invalid_argument("--option KEY=VALUE, got " + kv);
      sg::locate::set_locate_option(opt, kv.substr(0, eq), std::stod(kv.substr(eq + 1)));
    } else {
      throw std::invalid_argument("unknown argument '" + a + "'");
    }
  }
  sg::locate::check_locate_options(opt);
  // Every parallel_for_ on this thread: callgrind's --toggle-collect counts only the thread that
  // is inside sg_locate_pair, so work a pool thread took would be missed (counts varied by 10 %
  // from run to run with OPENCV_FOR_THREADS_NUM=1 alone).
  cv::setNumThreads(1);
  const cv::Mat l = cv::imread(dir + "/left.png", cv::IMREAD_COLOR);
  const cv::Mat r = cv::imread(dir + "/right.png", cv::IMREAD_COLOR);
  if (l.empty() || r.empty()) throw std::runtime_error("no left.png / right.png in " + dir);
  sg::locate::Locator loc(sg::locate::load_model(dir + "/" + model_file),
                          sg::calib::load_stereo_calibration(dir + "/calib.yaml"),
                          cv::Affine3d::Identity(), opt);
  std::printf("model %s: %d keypoints\n", model_file.c_str(), loc.model().size());
  sg::locate::LocateResult res;
  sg_locate_warm(loc, l, r, nullptr, &res);
  print("first call", res);
  std::optional<sg::locate::Instance> last;
  if (track && res.found) last = res.instances.front();
  sg_locate_warm(loc, l, r, last ? &*last : nullptr, &res);
  print("second call", res);
  if (moved) {
    const cv::Mat ml = cv::imread(dir + "/moved_left.png", cv::IMREAD_COLOR);
    const cv::Mat mr = cv::imread(dir + "/moved_right.png", cv::IMREAD_COLOR);
    if (ml.empty() || mr.empty()) throw std::runtime_error("no moved_left/right.png in " + dir);
    sg_locate_pair(loc, ml, mr, last ? &*last : nullptr, &res);
    print(track ? "counted call (moved part, tracking)" : "counted call (moved part, whole image)",
          res);
    return 0;
  }
  sg_locate_pair(loc, l, r, last ? &*last : nullptr, &res);
  print(track ? "counted call (tracking)" : "counted call (whole image)", res);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc == 3 && std::string(argv[1]) == "write") return write_case(argv[2]);
    if (argc >= 4 && std::string(argv[1]) == "run") return run(argc, argv);
    std::fprintf(stderr,
                 "usage: sg-locate-pi-workload write DIR | run DIR MODEL.yaml [--track] [--moved] "
                 "[--option KEY=VALUE ...]\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sg-locate-pi-workload: %s\n", e.what());
    return 1;
  }
}
