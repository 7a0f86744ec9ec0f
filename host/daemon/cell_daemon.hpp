// The vision daemon: cameras -> workpiece pose -> grasp over the serial link, as one state
// machine, with a capture thread and a processing thread joined by a queue that drops the oldest
// frame.
//
//   idle --frame--> search --part found--> locate --pose stable over N frames--> check
//   check --reachable (host IK) and link up--> grasp --Ack--> monitor --phase DONE--> done
//   any failure (unreachable, NACK, fault, timeout, link lost) --> search, up to max_attempts
//   per part, then the part is reported as failed.
//   any --stop command--> stopped --start--> search;  any --estop--> estop --reset--> stopped
//   (commands: daemon/cell_observer.hpp; cell.autostart 0 starts in `stopped`)
//
// Faults it rides out: a camera that stops delivering (reported after camera_timeout_s, then
// reopened with backoff), a camera that throws, a lost serial link (reconnected with backoff
// from 0.2 s up to link.reconnect_max_s; the firmware's watchdog stops the arm meanwhile).
// A camera that cannot be opened at all when the daemon starts is fatal (RunReport::fatal).
//
//   sg::daemon::CellDaemon d(config, std::move(deps), log);
//   sg::daemon::RunReport r = d.run(stop_flag);
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/affine.hpp>

#include <atomic>
#include <functional>
#include <future>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "armlink.pb.h"
#include "camera/stereo_source.hpp"
#include "core/arm_config.hpp"
#include "daemon/cell_config.hpp"
#include "daemon/cell_observer.hpp"
#include "daemon/json_log.hpp"
#include "daemon/stage_metrics.hpp"
#include "locate/locator.hpp"

namespace sg::daemon {

enum class CellState { idle, search, locate, check, grasp, monitor, done, stopped, estop };
const char* to_string(CellState s);

struct CellDeps {
  std::function<std::unique_ptr<camera::StereoSource>()> open_camera;  // throws when missing
  std::unique_ptr<locate::Locator> locator;
  armfw::ArmConfig arm;
  cv::Affine3d T_base_cam = cv::Affine3d::Identity();
  cv::Mat K1, D1;  // left camera intrinsics (optional; for the drawing of GraspRecord::match_px)
  std::string link_port;
  bool status_line = true;  // print the status line on stdout every status_period_s
  std::function<void(const armlink_Telemetry&)> on_telemetry;  // live telemetry (I/O thread)
  std::function<void(CellState from, CellState to)> on_state;
  std::vector<std::shared_ptr<CellObserver>> observers;  // web view, plant bridge, ...
  // Loads the locator of another model for the `model NAME` command (throws with a message);
  // unset: the command is refused.
  std::function<std::unique_ptr<locate::Locator>(const std::string& name)> load_locator;
  // What load_cell found worth saying but not fatal, one line each (the program logs them as
  // warn "setup"): a model whose views do not reach the camera's steepest view of the table.
  std::vector<std::string> setup_warnings;
};

struct PhaseTime {
  std::string phase;
  double seconds = 0;
};

struct GraspRecord {
  bool ok = false;
  std::string reason;      // when !ok: unreachable:<why>, nack:<...>, fault:<...>, ...
  cv::Affine3d T_cam_obj;  // the stable (averaged) pose that was acted on
  cv::Affine3d T_base_obj;
  cv::Affine3d T_base_tcp;            // the grasp pose sent
  locate::Instance instance;          // the newest detection of the window
  locate::LocateResult locate;        // its full result
  cv::Mat left, right;                // the frame it came from
  std::vector<cv::Point2f> match_px;  // model keypoints at the measured pose (left raw pixels)
  double stabilise_s = 0;             // first detection -> stable
  double check_ms = 0, send_ms = 0, sequence_s = 0;
  std::vector<PhaseTime> phases;  // grasp sequence phases from telemetry
  armlink_Telemetry final_telemetry = armlink_Telemetry_init_zero;
};

struct RunReport {
  std::string fatal;  // non-empty: the daemon could not run (missing camera, ...)
  int succeeded = 0, failed = 0;
  std::vector<GraspRecord> grasps;  // every completed or abandoned grasp, in order
  uint64_t frames_captured = 0, frames_processed = 0, frames_dropped = 0;
  double seconds = 0;
  double processed_fps() const { return seconds > 0 ? double(frames_processed) / seconds : 0; }
  int camera_stalls = 0, camera_reopens = 0, link_losses = 0, link_connects = 0;
  nlohmann::json metrics;  // per-stage latency
};

class CellDaemon {
 public:
  CellDaemon(CellConfig config, CellDeps deps, JsonLog& log);
  ~CellDaemon();
  CellDaemon(const CellDaemon&) = delete;
  CellDaemon& operator=(const CellDaemon&) = delete;

  // Runs until `stop` is set, cell.cycles grasps are over (succeeded or failed), or a fatal error.
  RunReport run(const std::atomic<bool>& stop);

  // Queues a command ("start", "stop", "estop", "reset", "model NAME"; cell_observer.hpp) from
  // any thread. The reply comes when the daemon has carried it out (within one frame period,
  // or at once while a grasp is monitored); unknown commands and commands given while the
  // daemon is not running are refused in the reply, never thrown.
  std::future<CommandReply> command(const std::string& cmd);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sg::daemon
