// What a running cell tells the outside (the web view, the plant bridge) and what it accepts.
//
// A CellObserver is handed to the daemon in CellDeps::observers. Its callbacks run on the
// daemon's threads (processing thread, link I/O thread, log writers): they must copy what they
// need into their own bounded queue and return at once, never block, never throw.
//
//   struct Printer : sg::daemon::CellObserver {
//     void on_status(const sg::daemon::CellStatus& s) override { queue.push(s.to_json()); }
//   };
//
// Commands go the other way, from any thread, through CellDaemon::command():
//   start   the cell looks for parts and grasps them (the state after launch, cell.autostart)
//   stop    no new grasp is started; a grasp under way is stopped (arm Stop); frames are still
//           processed and shown. State `stopped`.
//   estop   the arm's emergency stop (latched on the controller until reset). State `estop`.
//   reset   clears the controller's fault / e-stop latch (arm Reset); the cell stays stopped
//           until `start`.
//   model NAME  locate another workpiece model: NAME is a key of the config's `models:` map or a
//           model file (relative to the config's folder); refused during a grasp.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/affine.hpp>

#include <array>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "armlink.pb.h"
#include "daemon/stage_metrics.hpp"
#include "locate/locator.hpp"

namespace sg::daemon {

// Counters of the serial link (from link::ArmClient::Stats; zero while no link was ever up).
struct LinkCounters {
  uint64_t frames_rx = 0, frames_tx = 0, retransmits = 0, rx_errors = 0;
};

// A located pose (every frame where the part was found).
struct PoseEvent {
  double t = 0;
  uint64_t frame = 0;
  locate::Instance instance;       // T_cam_obj, T_base_obj, sigma, inliers, outline, ...
  nlohmann::json to_json() const;  // {"t","frame","camera":{position,quaternion},"base":{...},
                                   //  "sigma_position_m","sigma_rotation_deg","inliers",...}
};

// A snapshot of the cell, published on every state change and every daemon.status_period_s.
struct CellStatus {
  double t = 0;         // seconds since the daemon started
  std::string state;    // idle search locate check grasp monitor done stopped estop
  bool running = true;  // false after `stop` / `estop` until `start`
  std::string model;    // name of the workpiece model being located
  uint64_t frames = 0;  // frames processed
  uint64_t frames_captured = 0, frames_dropped = 0;
  double fps = 0;  // processed frames per second over the last status period
  bool camera_ok = false, link_up = false;
  LinkCounters link;
  int succeeded = 0, failed = 0;             // grasps
  std::optional<armlink_Telemetry> arm;      // last telemetry of the controller
  std::optional<PoseEvent> pose;             // the last pose located
  std::map<std::string, StageStats> stages;  // per-stage latency (ms), with histograms
  // {"t", "state", "running", "model", "frames", "frames_captured", "frames_dropped", "fps",
  //  "camera": {"ok"}, "link": {"up", "frames_rx", "frames_tx", "retransmits", "rx_errors"},
  //  "grasps": {"succeeded", "failed"}, "arm": null | {"state", "phase", "q", "q_cmd",
  //  "gripper_closed", "fault", "tcp": pose, ...}, "pose": null | PoseEvent::to_json(),
  //  "stages": {name: {"n", "last_ms", "mean_ms", "max_ms"}}}
  nlohmann::json to_json() const;
};

// One processed frame and what was found in it (the left raw image shares its pixels with the
// daemon: clone it, or keep the header only if you do not draw on it).
struct FrameEvent {
  double t = 0;
  uint64_t frame = 0;
  cv::Mat left;
  const locate::LocateResult* result = nullptr;  // valid during the callback only
};

class CellObserver {
 public:
  virtual ~CellObserver() = default;
  virtual void on_status(const CellStatus&) {}
  virtual void on_pose(const PoseEvent&) {}
  // {"t", "event": grasp_started|grasp_succeeded|grasp_failed|fault|command, ...fields}
  virtual void on_event(const nlohmann::json&) {}
  virtual void on_frame(const FrameEvent&) {}
  virtual void on_telemetry(const armlink_Telemetry&) {}
  virtual void on_log(const nlohmann::json&) {}  // every structured log line
};

struct CommandReply {
  bool ok = false;
  std::string message;  // what was done, or why it was refused
  nlohmann::json to_json() const { return {{"ok", ok}, {"message", message}}; }
};

// JSON of a pose: {"position": [x, y, z] (m), "quaternion": [w, x, y, z]}.
nlohmann::json pose_to_json(const cv::Affine3d& T);

}  // namespace sg::daemon
