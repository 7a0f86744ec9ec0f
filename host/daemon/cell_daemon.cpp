#include "daemon/cell_daemon.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <thread>

#include <opencv2/calib3d.hpp>

#include "daemon/capture_thread.hpp"
#include "daemon/link_keeper.hpp"
#include "daemon/pose_stability.hpp"
#include "daemon/reachability.hpp"
#include "link/arm_client.hpp"

namespace sg::daemon {

using Clock = std::chrono::steady_clock;

const char* to_string(CellState s) {
  switch (s) {
    case CellState::idle:
      return "idle";
    case CellState::search:
      return "search";
    case CellState::locate:
      return "locate";
    case CellState::check:
      return "check";
    case CellState::grasp:
      return "grasp";
    case CellState::monitor:
      return "monitor";
    case CellState::done:
      return "done";
  }
  return "?";
}

namespace {

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

nlohmann::json pose_json(const cv::Affine3d& T) {
  const cv::Vec3d t = T.translation();
  const armfw::Pose3 p = to_pose3(T);
  auto r6 = [](double v) { return std::round(v * 1e6) / 1e6; };
  return {{"position", {r6(t[0]), r6(t[1]), r6(t[2])}},
          {"quaternion", {r6(p.q[0]), r6(p.q[1]), r6(p.q[2]), r6(p.q[3])}}};
}

}  // namespace

struct CellDaemon::Impl {
  CellConfig cfg;
  CellDeps deps;
  JsonLog& log;
  StageMetrics metrics;
  ReachabilityCheck reach;
  LinkKeeper link;
  PoseStability stability;

  CellState state = CellState::idle;
  RunReport report;
  GraspRecord current;
  Clock::time_point first_seen;
  int lost = 0, attempts = 0, cycles = 0, misses = 0, unstable = 0;
  bool waiting_logged = false;
  cv::Mat calib_K, calib_D;  // left camera, for drawing

  std::mutex tel_mu;
  std::vector<PhaseTime> phases;
  armlink_MotionPhase last_phase = armlink_MotionPhase_PHASE_NONE;
  Clock::time_point phase_start;

  Impl(CellConfig c, CellDeps d, JsonLog& l)
      : cfg(std::move(c)),
        deps(std::move(d)),
        log(l),
        reach(deps.arm),
        link(deps.link_port, cfg.link.baud, cfg.link.reconnect_max_s, l),
        stability({cfg.cell.stable_frames, cfg.cell.stable_position_m,
                   cfg.cell.stable_rotation_deg * CV_PI / 180.0}) {
    link.on_telemetry([this](const armlink_Telemetry& t) { telemetry(t); });
    calib_K = deps.K1;
    calib_D = deps.D1;
  }

  void telemetry(const armlink_Telemetry& t) {
    {
      std::lock_guard<std::mutex> lk(tel_mu);
      if (t.phase != last_phase) {
        const auto now = Clock::now();
        if (last_phase != armlink_MotionPhase_PHASE_NONE)
          phases.push_back({link::phase_name(last_phase),
                            std::chrono::duration<double>(now - phase_start).count()});
        last_phase = t.phase;
        phase_start = now;
      }
    }
    if (deps.on_telemetry) deps.on_telemetry(t);
  }

  void go(CellState to, const nlohmann::json& why = nlohmann::json::object()) {
    if (to == state) return;
    nlohmann::json f = {{"from", to_string(state)}, {"to", to_string(to)}};
    for (auto it = why.begin(); it != why.end(); ++it) f[it.key()] = it.value();
    log.info("state", f);
    const CellState from = state;
    state = to;
    if (deps.on_state) deps.on_state(from, to);
  }

  void finish_grasp(bool ok, const std::string& reason) {
    current.ok = ok;
    current.reason = reason;
    nlohmann::json f = {{"attempt", attempts + 1},
                        {"grasp_base", pose_json(current.T_base_tcp)},
                        {"object_base", pose_json(current.T_base_obj)}};
    if (ok) {
      f["sequence_s"] = current.sequence_s;
      log.info("grasp_done", f);
      ++report.succeeded;
      report.grasps.push_back(current);
      ++cycles;
      attempts = 0;
      go(CellState::done);
    } else {
      f["reason"] = reason;
      ++attempts;
      if (attempts >= cfg.cell.max_attempts) {
        log.error("grasp_failed", f);
        ++report.failed;
        report.grasps.push_back(current);
        ++cycles;
        attempts = 0;
      } else {
        log.warn("grasp_retry", f);
      }
    }
    stability.reset();
    go(CellState::search);
  }

  void project_model(GraspRecord& g) const {
    const auto& pts = deps.locator->model().object_points;
    if (pts.empty() || calib_K.empty()) return;
    std::vector<cv::Point3f> sub;
    const size_t step = std::max<size_t>(1, pts.size() / 400);
    for (size_t i = 0; i < pts.size(); i += step) sub.push_back(pts[i]);
    cv::projectPoints(sub, g.T_cam_obj.rvec(), g.T_cam_obj.translation(), calib_K, calib_D,
                      g.match_px);
  }

  std::array<double, 6> joints_now() {
    std::array<double, 6> q{};
    if (link::ArmClient* c = link.get())
      if (auto t = c->last_telemetry())
        for (pb_size_t i = 0; i < t->q_count && i < 6; ++i) q[i] = t->q[i];
    return q;
  }

  void on_result(const camera::StereoFrame& f, const locate::LocateResult& r) {
    if (state == CellState::idle || state == CellState::done) go(CellState::search);
    if (state == CellState::search) {
      if (!r.found) {
        if (misses++ % 30 == 0)
          log.info("not_found", {{"reason", locate::to_string(r.reason)},
                                 {"features", r.features},
                                 {"matches", r.matches},
                                 {"frame", f.index}});
        return;
      }
      misses = 0;
      stability.reset();
      lost = 0;
      first_seen = Clock::now();
      go(CellState::locate, {{"inliers", r.instances[0].inliers}});
    }
    if (state == CellState::locate) {
      if (!r.found) {
        if (++lost > cfg.cell.lost_frames) go(CellState::search, {{"reason", "part lost"}});
        return;
      }
      lost = 0;
      const locate::Instance& in = r.instances[0];
      if (!stability.add(in.T_cam_obj)) {
        if (++unstable % (10 * cfg.cell.stable_frames) == 0)
          log.warn("pose_unstable", {{"frames", unstable},
                                     {"agreeing", stability.count()},
                                     {"tolerance_m", cfg.cell.stable_position_m},
                                     {"tolerance_deg", cfg.cell.stable_rotation_deg}});
        return;
      }
      unstable = 0;
      current = GraspRecord{};
      current.T_cam_obj = stability.mean();
      current.T_base_obj = deps.T_base_cam * current.T_cam_obj;
      current.instance = in;
      current.locate = r;
      current.left = f.left;
      current.right = f.right;
      project_model(current);
      current.stabilise_s = std::chrono::duration<double>(Clock::now() - first_seen).count();
      waiting_logged = false;
      go(CellState::check, {{"object_base", pose_json(current.T_base_obj)},
                            {"stable_frames", cfg.cell.stable_frames}});
    }
    if (state == CellState::check) check_and_grasp();
  }

  void check_and_grasp() {
    link::ArmClient* arm = link.get();
    if (!arm) {
      if (!waiting_logged) log.warn("waiting_for_link", {{"port", deps.link_port}});
      waiting_logged = true;
      return;
    }
    const auto t0 = Clock::now();
    const cv::Affine3d T_grasp = current.T_base_obj * deps.locator->model().T_obj_grasp;
    const Reach rc = reach.check(T_grasp, joints_now(), cfg.cell.approach_m);
    current.check_ms = ms_since(t0);
    metrics.add("reach_check", current.check_ms);
    current.T_base_tcp = rc.ok ? rc.T_base_tcp : T_grasp;
    if (!rc.ok) {
      finish_grasp(false, "unreachable:" + rc.why);
      return;
    }
    go(CellState::grasp, {{"half_turn", rc.twin}});
    {
      std::lock_guard<std::mutex> lk(tel_mu);
      phases.clear();
      last_phase = armlink_MotionPhase_PHASE_NONE;
    }
    const auto t1 = Clock::now();
    link::Result res;
    try {
      res = arm->move_to_pose(to_pose3(rc.T_base_tcp), float(cfg.cell.approach_m),
                              float(cfg.cell.retreat_m), true, std::nullopt, float(cfg.cell.speed));
    } catch (const std::exception& e) {
      link.lost(e.what());
      finish_grasp(false, std::string("link_lost: ") + e.what());
      return;
    }
    current.send_ms = ms_since(t1);
    metrics.add("send_grasp", current.send_ms);
    log.info("grasp_sent", {{"grasp_base", pose_json(rc.T_base_tcp)},
                            {"ack", res.ok},
                            {"round_trip_ms", current.send_ms}});
    if (!res.ok) {
      finish_grasp(false, "nack:" + res.error_text());
      return;
    }
    go(CellState::monitor);
    monitor(arm, res.seq, t1);
  }

  void monitor(link::ArmClient* arm, uint32_t seq, Clock::time_point t_sent) {
    const auto deadline =
        t_sent + std::chrono::milliseconds(static_cast<long>(cfg.cell.grasp_timeout_s * 1000));
    while (Clock::now() < deadline) {
      if (!arm->link_ok()) {
        link.lost("controller silent during the grasp");
        finish_grasp(false, "link_lost during the grasp sequence");
        return;
      }
      const auto t = arm->last_telemetry();
      if (t && t->last_seq >= seq) {
        const bool rest = t->state != armlink_ArmState_STATE_MOVING;
        if (t->state == armlink_ArmState_STATE_FAULT || t->state == armlink_ArmState_STATE_ESTOP) {
          current.final_telemetry = *t;
          finish_grasp(false, std::string("fault:") + link::fault_name(t->fault));
          return;
        }
        if (rest && t->phase == armlink_MotionPhase_PHASE_DONE) {
          current.final_telemetry = *t;
          current.sequence_s = std::chrono::duration<double>(Clock::now() - t_sent).count();
          metrics.add("grasp_sequence", current.sequence_s * 1000.0);
          {
            std::lock_guard<std::mutex> lk(tel_mu);
            current.phases = phases;
          }
          if (!t->gripper_closed) {
            finish_grasp(false, "gripper did not close");
          } else {
            finish_grasp(true, "");
          }
          return;
        }
        if (rest && t->state == armlink_ArmState_STATE_STOPPED) {
          current.final_telemetry = *t;
          finish_grasp(false, "arm stopped before the sequence finished");
          return;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    finish_grasp(false, "timeout: grasp sequence not done after " +
                            std::to_string(cfg.cell.grasp_timeout_s) + " s");
  }

  void status_line(const CaptureThread& cap, const DropOldestQueue<camera::StereoFrame>& q,
                   double fps) {
    if (!deps.status_line) return;
    const StageStats loc = metrics.get("locate");
    std::printf(
        "[cell] state=%-7s camera=%s link=%s fps=%.1f frames=%llu dropped=%llu locate=%.1fms "
        "grasps=%d/%d\n",
        to_string(state), cap.delivering() ? "ok" : "down", link.up() ? "up" : "down", fps,
        static_cast<unsigned long long>(cap.captured()),
        static_cast<unsigned long long>(q.dropped()), loc.last_ms, report.succeeded,
        report.succeeded + report.failed);
    std::fflush(stdout);
  }
};

CellDaemon::CellDaemon(CellConfig config, CellDeps deps, JsonLog& log)
    : impl_(std::make_unique<Impl>(std::move(config), std::move(deps), log)) {}
CellDaemon::~CellDaemon() = default;

RunReport CellDaemon::run(const std::atomic<bool>& stop) {
  Impl& m = *impl_;
  DropOldestQueue<camera::StereoFrame> queue(static_cast<size_t>(m.cfg.daemon.queue_depth));
  CaptureThread cap(m.deps.open_camera, queue, m.cfg.daemon.camera_timeout_s, m.log);
  m.log.info("start", {{"config", m.cfg.file.string()},
                       {"port", m.deps.link_port},
                       {"cycles", m.cfg.cell.cycles},
                       {"model", m.deps.locator->model().name}});
  const auto t0 = Clock::now();
  auto next_status = t0;
  uint64_t status_frames = 0;
  auto status_t = t0;
  cap.start();
  m.link.get();
  cv::Rect track;  // search region of the next pair (raw left pixels); empty: the whole image
  while (!stop) {
    if (cap.fatal()) {
      m.report.fatal = cap.fatal_error();
      break;
    }
    if (m.cfg.cell.cycles > 0 && m.cycles >= m.cfg.cell.cycles) break;
    if (Clock::now() >= next_status) {
      const double dt = std::chrono::duration<double>(Clock::now() - status_t).count();
      const double fps = dt > 0 ? double(m.report.frames_processed - status_frames) / dt : 0;
      m.status_line(cap, queue, fps);
      status_frames = m.report.frames_processed;
      status_t = Clock::now();
      next_status = status_t + std::chrono::milliseconds(
                                   static_cast<long>(m.cfg.daemon.status_period_s * 1000));
    }
    if (m.state == CellState::check) m.check_and_grasp();
    if (!m.link.up()) m.link.get();
    std::optional<camera::StereoFrame> f = queue.pop(std::chrono::milliseconds(100));
    if (!f) continue;
    locate::LocateResult r;
    const auto tl = Clock::now();
    try {
      r = m.deps.locator->locate(f->left, f->right, track);
    } catch (const std::exception& e) {
      m.log.error("locate_error", {{"frame", f->index}, {"error", e.what()}});
      continue;
    }
    m.metrics.add("locate", ms_since(tl));
    const locate::StageTimings& st = r.timings_ms;
    for (auto [k, v] : {std::pair{"rectify", st.rectify}, std::pair{"features", st.features},
                        std::pair{"match", st.match}, std::pair{"homography", st.homography},
                        std::pair{"stereo", st.stereo}, std::pair{"centre", st.centre},
                        std::pair{"pose", st.pose}, std::pair{"align", st.align}})
      m.metrics.add(std::string("locate.") + k, v);
    ++m.report.frames_processed;
    // Tracking: the next pair is searched around this one's best instance only (a lost part
    // brings back the whole image on the pair after).
    track = cv::Rect();
    if (m.cfg.daemon.track && r.found)
      track = locate::tracking_region(r.instances.front(), f->left.size());
    m.on_result(*f, r);
  }
  cap.stop();
  RunReport& rep = m.report;
  rep.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  rep.frames_captured = cap.captured();
  rep.frames_dropped = queue.dropped();
  rep.camera_stalls = cap.stalls();
  rep.camera_reopens = cap.reopens();
  rep.link_losses = m.link.losses();
  rep.link_connects = m.link.connects();
  rep.metrics = m.metrics.to_json();
  m.log.info("stop", {{"succeeded", rep.succeeded},
                      {"failed", rep.failed},
                      {"frames", rep.frames_processed},
                      {"fps", rep.processed_fps()},
                      {"dropped", rep.frames_dropped},
                      {"metrics", rep.metrics},
                      {"fatal", rep.fatal}});
  return rep;
}

}  // namespace sg::daemon
