// `stereograsp demo`: the whole cell with no hardware. The sim camera renders the demo cell
// (host/sim/demo_cell.hpp) with the workpiece at a seeded random pose, armfw-emu (found next
// to this program) runs the arm, the daemon locates the part, sends the grasp over the serial
// protocol and watches the grasp sequence in the telemetry.
//   stereograsp demo [--seed N] [--out DIR] [--emu-speed S] [--json]
//   stereograsp demo --export-cell DIR     writes the cell's calibration, hand-eye and model
// Prints the measured pose next to the ground truth, the errors, the time per stage and as the
// last line `grasp: succeeded` or `grasp: failed (REASON)`; writes DIR/annotated.png and
// DIR/demo-log.jsonl. Exit status 0 only if the grasp succeeded within 1 mm and 0.5 deg.
#include <opencv2/imgcodecs.hpp>

#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>

#include "calib/hand_eye_file.hpp"
#include "calib/stereo_calibration.hpp"
#include "command.hpp"
#include "daemon/annotate.hpp"
#include "daemon/cell_daemon.hpp"
#include "daemon/emulator_process.hpp"
#include "daemon/pose_stability.hpp"
#include "geometry/rotation.hpp"
#include "link/arm_client.hpp"
#include "sim/demo_cell.hpp"
#include "sim/sim_stereo_source.hpp"

namespace {

constexpr double kMaxPositionErrorM = 0.001;
constexpr double kMaxRotationErrorDeg = 0.5;
constexpr double kMaxGraspMissM = 0.005;  // the gripper closes on the part within this

struct DemoArgs {
  uint64_t seed = 1;
  std::string out = "demo-out", export_dir;
  double emu_speed = 1.0;
  bool json = false;
};

void make_dir(const std::string& d) {
  std::error_code ec;
  std::filesystem::create_directories(d, ec);
  if (ec) throw sg::cli::Failure("cannot create output folder " + d + ": " + ec.message(), 2);
}

void export_cell(const std::string& dir) {
  make_dir(dir);
  const sg::sim::DemoCell cell = sg::sim::demo_cell();
  auto textures = std::make_shared<const sg::sim::TextureSet>();
  try {
    sg::calib::save_stereo_calibration(dir + "/stereo_calibration.yaml", cell.rig);
    sg::calib::HandEyeFile he;
    he.T_base_cam = cell.T_base_cam;
    he.method = "stereograsp demo: the simulated cell's camera placement";
    sg::calib::save_hand_eye(dir + "/handeye.yaml", he);
    sg::locate::save_model(dir + "/workpiece.yaml.gz", sg::sim::demo_model(cell, textures));
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  std::printf("wrote %s/stereo_calibration.yaml, handeye.yaml, workpiece.yaml.gz\n", dir.c_str());
}

std::string vec_mm(const cv::Vec3d& v) {
  char b[96];
  std::snprintf(b, sizeof b, "(%8.2f %8.2f %8.2f) mm", v[0] * 1e3, v[1] * 1e3, v[2] * 1e3);
  return b;
}

std::string rpy_deg(const cv::Matx33d& R) {
  const cv::Vec3d rv = cv::Affine3d(R).rvec();
  char b[96];
  std::snprintf(b, sizeof b, "rot (%7.2f %7.2f %7.2f) deg", rv[0] * 180 / CV_PI,
                rv[1] * 180 / CV_PI, rv[2] * 180 / CV_PI);
  return b;
}

// Returns the exit status; everything it owns is released before the caller exits.
int demo(const DemoArgs& a) {
  make_dir(a.out);
  const sg::sim::DemoCell cell = sg::sim::demo_cell();
  auto textures = std::make_shared<const sg::sim::TextureSet>();
  const sg::sim::SimScene scene = sg::sim::demo_scene(cell, *textures, a.seed);
  const cv::Affine3d T_cam_true = scene.objects[0].T_cam_obj;
  const cv::Affine3d T_base_true = cell.T_base_cam * T_cam_true;
  std::printf("== StereoGrasp demo, seed %llu\n", static_cast<unsigned long long>(a.seed));
  std::printf("   scene: %s on the table, %zu clutter objects, camera %.2f m away\n",
              scene.objects[0].name.c_str(), scene.objects.size() - 1,
              cv::norm(T_cam_true.translation()));

  {
    sg::sim::SimStereoSource first(cell.rig, textures, scene);
    const auto f = first.next(std::chrono::milliseconds(0));
    cv::imwrite(a.out + "/scene-left.png", f->left);
    cv::imwrite(a.out + "/scene-right.png", f->right);
  }
  std::printf("== workpiece model (rendered face of the part, %s)\n", cell.part.texture.c_str());
  sg::locate::WorkpieceModel model = sg::sim::demo_model(cell, textures);
  std::printf("   %d keypoints from %d views\n", model.size(), model.views);

  std::printf("== firmware emulator\n");
  std::unique_ptr<sg::daemon::EmulatorProcess> emu;
  try {
    char sp[32];
    std::snprintf(sp, sizeof sp, "%g", a.emu_speed);
    emu = std::make_unique<sg::daemon::EmulatorProcess>(sg::daemon::sibling_executable("armfw-emu"),
                                                        std::vector<std::string>{"--speed", sp});
  } catch (const std::exception& e) {
    std::printf("grasp: failed (%s)\n", e.what());
    return 3;
  }
  std::printf("   armfw-emu on %s\n", emu->port().c_str());

  sg::daemon::CellConfig cfg;
  cfg.cell.cycles = 1;
  cfg.cell.max_attempts = 2;
  cfg.daemon.log = a.out + "/demo-log.jsonl";
  std::filesystem::remove(cfg.daemon.log);
  sg::daemon::CellDeps deps;
  deps.T_base_cam = cell.T_base_cam;
  deps.K1 = cell.rig.K1;
  deps.D1 = cell.rig.D1;
  deps.link_port = emu->port();
  deps.status_line = false;
  deps.locator = std::make_unique<sg::locate::Locator>(std::move(model), cell.rig, cell.T_base_cam);
  deps.open_camera = [&]() {
    return std::make_unique<sg::sim::SimStereoSource>(cell.rig, textures, scene);
  };
  deps.arm = armfw::default_arm_config();
  std::mutex out_mu;
  armlink_MotionPhase shown = armlink_MotionPhase_PHASE_NONE;
  deps.on_telemetry = [&](const armlink_Telemetry& t) {
    std::lock_guard<std::mutex> lk(out_mu);
    if (t.phase == shown || t.phase == armlink_MotionPhase_PHASE_NONE) return;
    shown = t.phase;
    std::printf("   arm %-12s tcp (%6.1f %6.1f %6.1f) mm  gripper %s\n",
                sg::link::phase_name(t.phase), t.tcp.position.x * 1e3, t.tcp.position.y * 1e3,
                t.tcp.position.z * 1e3, t.gripper_closed ? "closed" : "open");
    std::fflush(stdout);
  };
  deps.on_state = [&](sg::daemon::CellState from, sg::daemon::CellState to) {
    std::lock_guard<std::mutex> lk(out_mu);
    std::printf("   cell %s -> %s\n", sg::daemon::to_string(from), sg::daemon::to_string(to));
    std::fflush(stdout);
  };
  std::printf("== cell\n");
  sg::daemon::JsonLog log(cfg.daemon.log);
  std::atomic<bool> stop{false};
  sg::daemon::RunReport r;
  {
    sg::daemon::CellDaemon daemon(cfg, std::move(deps), log);
    r = daemon.run(stop);
  }
  emu.reset();
  if (!r.fatal.empty() || r.grasps.empty()) {
    std::printf("grasp: failed (%s)\n", r.fatal.empty() ? "no grasp attempted" : r.fatal.c_str());
    return 1;
  }
  const sg::daemon::GraspRecord& g = r.grasps.back();

  const double pos_err = cv::norm(g.T_cam_obj.translation() - T_cam_true.translation());
  const double rot_err =
      sg::geometry::rotation_angle_between(T_cam_true.rotation(), g.T_cam_obj.rotation()) * 180 /
      CV_PI;
  const cv::Affine3d T_grasp_true = T_base_true * cell.T_obj_grasp;
  const double miss = cv::norm(g.T_base_tcp.translation() - T_grasp_true.translation());
  std::printf("== pose of the workpiece (robot base frame)\n");
  std::printf("   measured %s  %s\n", vec_mm(g.T_base_obj.translation()).c_str(),
              rpy_deg(g.T_base_obj.rotation()).c_str());
  std::printf("   truth    %s  %s\n", vec_mm(T_base_true.translation()).c_str(),
              rpy_deg(T_base_true.rotation()).c_str());
  std::printf("   camera frame: measured %s, truth %s\n", vec_mm(g.T_cam_obj.translation()).c_str(),
              vec_mm(T_cam_true.translation()).c_str());

  const std::string img = a.out + "/annotated.png";
  const bool wrote = cv::imwrite(img, sg::daemon::annotate(g, cell.rig, T_cam_true));

  std::printf("== summary\n");
  std::printf("   position error     %7.3f mm   (target <= %.1f mm)\n", pos_err * 1e3,
              kMaxPositionErrorM * 1e3);
  std::printf("   orientation error  %7.3f deg  (target <= %.1f deg)\n", rot_err,
              kMaxRotationErrorDeg);
  std::printf("   grasp point off    %7.3f mm   (gripper tolerance %.0f mm)\n", miss * 1e3,
              kMaxGraspMissM * 1e3);
  std::printf("   inliers %d, stereo points %d, reprojection %.2f px\n", g.instance.inliers,
              g.instance.stereo_points, g.instance.reprojection_px);
  const auto& lt = g.locate.timings_ms;
  std::printf(
      "   locate      %7.1f ms (rectify %.1f, features %.1f, match %.1f, homography %.1f, "
      "stereo %.1f, centre %.1f, pose %.1f, align %.1f)\n",
      lt.total, lt.rectify, lt.features, lt.match, lt.homography, lt.stereo, lt.centre, lt.pose,
      lt.align);
  std::printf("   stabilise   %7.3f s  (%d frames)\n", g.stabilise_s, cfg.cell.stable_frames);
  std::printf("   reach check %7.3f ms\n", g.check_ms);
  std::printf("   send grasp  %7.1f ms (command round trip)\n", g.send_ms);
  for (const auto& p : g.phases) std::printf("   %-11s %7.2f s\n", p.phase.c_str(), p.seconds);
  std::printf("   sequence    %7.2f s\n", g.sequence_s);
  std::printf("   frames: %llu processed at %.1f Hz, %llu dropped\n",
              static_cast<unsigned long long>(r.frames_processed), r.processed_fps(),
              static_cast<unsigned long long>(r.frames_dropped));
  std::printf("   annotated image: %s%s\n", img.c_str(), wrote ? "" : " (could not be written)");
  if (a.json) {
    nlohmann::json j = {{"seed", a.seed},
                        {"position_error_mm", pos_err * 1e3},
                        {"orientation_error_deg", rot_err},
                        {"grasp_miss_mm", miss * 1e3},
                        {"grasp_ok", g.ok},
                        {"reason", g.reason},
                        {"metrics", r.metrics}};
    std::printf("   json: %s\n", j.dump().c_str());
  }

  std::string reason;
  if (!g.ok)
    reason = g.reason;
  else if (miss > kMaxGraspMissM)
    reason = "the gripper missed the part";
  if (!reason.empty()) {
    std::printf("grasp: failed (%s)\n", reason.c_str());
    return 1;
  }
  if (pos_err > kMaxPositionErrorM || rot_err > kMaxRotationErrorDeg) {
    char b[160];
    std::snprintf(b, sizeof b, "pose error %.2f mm / %.2f deg beyond the %.1f mm / %.1f deg target",
                  pos_err * 1e3, rot_err, kMaxPositionErrorM * 1e3, kMaxRotationErrorDeg);
    std::printf("grasp: failed (%s)\n", b);
    return 1;
  }
  std::printf("grasp: succeeded\n");
  return 0;
}

void add_demo(CLI::App& app) {
  auto a = std::make_shared<DemoArgs>();
  auto* c = app.add_subcommand("demo",
                               "The whole cell with no hardware: sim camera, locate, grasp on the "
                               "emulated arm");
  c->group("Cell");
  c->add_option("--seed", a->seed, "scene seed (the workpiece's pose)");
  c->add_option("-o,--out", a->out, "folder for annotated.png and demo-log.jsonl");
  c->add_option("--emu-speed", a->emu_speed, "emulated time per real time")
      ->check(CLI::Range(0.1, 100.0));
  c->add_option("--export-cell", a->export_dir,
                "write the demo cell's calibration, hand-eye and model to this folder, then exit");
  c->add_flag("--json", a->json, "also print the summary as one JSON line");
  c->callback([a] {
    if (!a->export_dir.empty()) {
      export_cell(a->export_dir);
      return;
    }
    const int status = demo(*a);
    std::fflush(stdout);
    if (status != 0) std::exit(status);
  });
}

}  // namespace

SG_CLI_COMMAND(demo, add_demo);
