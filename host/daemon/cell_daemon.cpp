#include "daemon/cell_daemon.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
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
    case CellState::stopped:
      return "stopped";
    case CellState::estop:
      return "estop";
  }
  return "?";
}

namespace {

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

nlohmann::json pose_json(const cv::Affine3d& T) {
  return pose_to_json(T);
}

struct PendingCommand {
  std::string line;
  std::promise<CommandReply> reply;
};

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
  armlink_FaultCode last_fault = armlink_FaultCode_FAULT_NONE;
  Clock::time_point phase_start;

  // Commands and what the observers see (cell_observer.hpp).
  bool running = true, estopped = false;
  std::string model_name;
  std::optional<PoseEvent> last_pose;
  double last_fps = 0;
  const CaptureThread* cap = nullptr;
  const DropOldestQueue<camera::StereoFrame>* queue = nullptr;
  std::mutex cmd_mu;
  std::deque<PendingCommand> cmds;
  bool accepting = false;  // under cmd_mu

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
    model_name = deps.locator->model().name;
  }

  template <class F>
  void each_observer(F f) {
    for (auto& o : deps.observers) {
      try {
        f(*o);
      } catch (...) {  // an observer must not throw; one that does is not our failure
      }
    }
  }

  CellState rest_state() const {
    return running ? CellState::search : estopped ? CellState::estop : CellState::stopped;
  }

  CellStatus status() {
    CellStatus s;
    s.t = log.seconds();
    s.state = to_string(state);
    s.running = running;
    s.model = model_name;
    s.frames = report.frames_processed;
    s.frames_captured = cap ? cap->captured() : 0;
    s.frames_dropped = queue ? queue->dropped() : 0;
    s.fps = last_fps;
    s.camera_ok = cap && cap->delivering();
    s.link_up = link.up();
    if (link::ArmClient* c = link.up() ? link.get() : nullptr) {
      const link::LinkStats st = c->stats();
      s.link = {st.frames_rx, st.frames_tx, st.retransmits, st.rx_errors};
      s.arm = c->last_telemetry();
    }
    s.succeeded = report.succeeded;
    s.failed = report.failed;
    s.pose = last_pose;
    s.stages = metrics.snapshot();
    return s;
  }

  void publish_status() {
    if (deps.observers.empty()) return;
    const CellStatus s = status();
    each_observer([&](CellObserver& o) { o.on_status(s); });
  }

  void event(const std::string& name, nlohmann::json f = nlohmann::json::object()) {
    if (deps.observers.empty()) return;
    f["event"] = name;
    f["t"] = std::round(log.seconds() * 1000.0) / 1000.0;
    each_observer([&](CellObserver& o) { o.on_event(f); });
  }

  void telemetry(const armlink_Telemetry& t) {
    bool new_fault = false;
    {
      std::lock_guard<std::mutex> lk(tel_mu);
      const armlink_FaultCode f =
          t.state == armlink_ArmState_STATE_FAULT ? t.fault : armlink_FaultCode_FAULT_NONE;
      new_fault = f != armlink_FaultCode_FAULT_NONE && f != last_fault;
      last_fault = f;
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
    if (new_fault) event("fault", {{"fault", link::fault_name(t.fault)}});
    each_observer([&](CellObserver& o) { o.on_telemetry(t); });
  }

  void go(CellState to, const nlohmann::json& why = nlohmann::json::object()) {
    if (to == state) return;
    nlohmann::json f = {{"from", to_string(state)}, {"to", to_string(to)}};
    for (auto it = why.begin(); it != why.end(); ++it) f[it.key()] = it.value();
    log.info("state", f);
    const CellState from = state;
    state = to;
    if (deps.on_state) deps.on_state(from, to);
    publish_status();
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
      event("grasp_succeeded", f);
      ++report.succeeded;
      report.grasps.push_back(current);
      ++cycles;
      attempts = 0;
      go(CellState::done);
    } else {
      f["reason"] = reason;
      ++attempts;
      f["final"] = attempts >= cfg.cell.max_attempts;
      event("grasp_failed", f);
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
    go(rest_state());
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
    if (!deps.observers.empty()) {
      const double t = log.seconds();
      if (r.found) last_pose = PoseEvent{t, f.index, r.instances.front()};
      const FrameEvent fe{t, f.index, f.left, &r};
      each_observer([&](CellObserver& o) {
        o.on_frame(fe);
        if (r.found) o.on_pose(*last_pose);
      });
    }
    if (!running) return;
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
      go(CellState::locate,
         {{"inliers", r.instances[0].inliers}, {"found_by", r.instances[0].found_by}});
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
    if (!running) return;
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
    event("grasp_started", {{"attempt", attempts + 1},
                            {"grasp_base", pose_json(rc.T_base_tcp)},
                            {"object_base", pose_json(current.T_base_obj)}});
    go(CellState::monitor);
    monitor(arm, res.seq, t1);
  }

  void monitor(link::ArmClient* arm, uint32_t seq, Clock::time_point t_sent) {
    const auto deadline =
        t_sent + std::chrono::milliseconds(static_cast<long>(cfg.cell.grasp_timeout_s * 1000));
    auto next_status = Clock::now();
    while (Clock::now() < deadline) {
      // The observers see the arm move during the sequence, not only before and after it.
      if (Clock::now() >= next_status) {
        publish_status();
        next_status = Clock::now() + std::chrono::milliseconds(
                                         static_cast<long>(cfg.daemon.status_period_s * 1000));
      }
      poll_commands();
      if (!running) {
        finish_grasp(false, estopped ? "estop: by command" : "stopped: by command");
        return;
      }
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

  CommandReply refuse(std::string why) { return {false, std::move(why)}; }

  CommandReply execute(const std::string& line) {
    std::istringstream in(line);
    std::string verb, arg, extra;
    in >> verb >> arg >> extra;
    const bool grasping = state == CellState::grasp || state == CellState::monitor;
    if (verb == "start" && arg.empty()) {
      if (estopped) return refuse("the arm is e-stopped: reset first");
      if (running) return {true, "already running"};
      running = true;
      stability.reset();
      go(CellState::search);
      return {true, "started"};
    }
    if (verb == "stop" && arg.empty()) {
      running = false;
      std::string how = "stopped";
      if (grasping)
        if (link::ArmClient* arm = link.get()) {
          try {
            how = arm->stop().ok ? "stopped; the arm was stopped" : "stopped; arm Stop refused";
          } catch (const std::exception& e) {
            link.lost(e.what());
            how = "stopped; the link was lost";
          }
        }
      if (!grasping) go(rest_state());
      return {true, how};
    }
    if (verb == "estop" && arg.empty()) {
      running = false;
      estopped = true;
      link::ArmClient* arm = link.get();
      CommandReply r{false,
                     "e-stop not delivered: no link (the controller's watchdog stops the arm)"};
      if (arm) {
        try {
          const link::Result res = arm->estop();
          r = res.ok ? CommandReply{true, "e-stopped"}
                     : refuse("arm EStop refused: " + res.error_text());
        } catch (const std::exception& e) {
          link.lost(e.what());
          r = refuse(std::string("e-stop not delivered: ") + e.what());
        }
      }
      if (!grasping) go(CellState::estop);
      return r;
    }
    if (verb == "reset" && arg.empty()) {
      link::ArmClient* arm = link.get();
      if (!arm) return refuse("no link to the controller");
      try {
        const link::Result res = arm->reset();
        if (!res.ok) return refuse("arm Reset refused: " + res.error_text());
      } catch (const std::exception& e) {
        link.lost(e.what());
        return refuse(std::string("reset not delivered: ") + e.what());
      }
      estopped = false;
      if (!running) go(CellState::stopped);
      return {true, running ? "reset; running" : "reset; stopped until start"};
    }
    if (verb == "model" && !arg.empty() && extra.empty()) {
      if (grasping) return refuse("a grasp is under way: stop first");
      if (!deps.load_locator) return refuse("this cell cannot load models");
      try {
        deps.locator = deps.load_locator(arg);
      } catch (const std::exception& e) {
        return refuse(e.what());
      }
      model_name = deps.locator->model().name;
      stability.reset();
      if (running) go(CellState::search);
      publish_status();
      return {true, "model " + model_name};
    }
    return refuse("unknown command '" + line + "' (start, stop, estop, reset, model NAME)");
  }

  void poll_commands() {
    for (;;) {
      PendingCommand c;
      {
        std::lock_guard<std::mutex> lk(cmd_mu);
        if (cmds.empty()) return;
        c = std::move(cmds.front());
        cmds.pop_front();
      }
      CommandReply r;
      try {
        r = execute(c.line);
      } catch (const std::exception& e) {
        r = refuse(e.what());
      }
      log.info("command", {{"cmd", c.line}, {"ok", r.ok}, {"message", r.message}});
      event("command", {{"cmd", c.line}, {"ok", r.ok}, {"message", r.message}});
      c.reply.set_value(r);
    }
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

std::future<CommandReply> CellDaemon::command(const std::string& cmd) {
  Impl& m = *impl_;
  PendingCommand c{cmd, {}};
  std::future<CommandReply> f = c.reply.get_future();
  std::lock_guard<std::mutex> lk(m.cmd_mu);
  if (!m.accepting) {
    c.reply.set_value({false, "the cell is not running"});
  } else {
    m.cmds.push_back(std::move(c));
  }
  return f;
}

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
  m.cap = &cap;
  m.queue = &queue;
  {
    std::lock_guard<std::mutex> lk(m.cmd_mu);
    m.accepting = true;
  }
  if (!m.cfg.cell.autostart) {
    m.running = false;
    m.go(CellState::stopped, {{"reason", "cell.autostart is 0: waiting for start"}});
  }
  cap.start();
  m.link.get();
  // The instances the next pair is tracked from (Locator::track); none: the whole image. Every
  // daemon.redetect_every-th tracked pair, the whole image as well (Locator::redetect).
  std::vector<locate::Instance> last;
  int tracked_pairs = 0;
  int whole_misses = 0;  // whole-image pairs in a row that found nothing (plane_view_due)
  while (!stop) {
    if (cap.fatal()) {
      m.report.fatal = cap.fatal_error();
      break;
    }
    if (m.cfg.cell.cycles > 0 && m.cycles >= m.cfg.cell.cycles) break;
    if (Clock::now() >= next_status) {
      const double dt = std::chrono::duration<double>(Clock::now() - status_t).count();
      const double fps = dt > 0 ? double(m.report.frames_processed - status_frames) / dt : 0;
      m.last_fps = fps;
      m.status_line(cap, queue, fps);
      m.publish_status();
      status_frames = m.report.frames_processed;
      status_t = Clock::now();
      next_status = status_t + std::chrono::milliseconds(
                                   static_cast<long>(m.cfg.daemon.status_period_s * 1000));
    }
    m.poll_commands();
    if (m.state == CellState::check) m.check_and_grasp();
    if (!m.link.up()) m.link.get();
    std::optional<camera::StereoFrame> f = queue.pop(std::chrono::milliseconds(100));
    if (!f) continue;
    locate::LocateResult r;
    const auto tl = Clock::now();
    try {
      const int every = m.cfg.daemon.redetect_every;
      const bool redetect = every > 0 && tracked_pairs >= every;
      if (last.empty()) {
        tracked_pairs = 0;  // the whole image now: the count starts again
        const bool pv = plane_view_due(m.cfg.daemon, whole_misses);
        r = m.deps.locator->locate(f->left, f->right,
                                   pv ? locate::Locator::PlaneViewSearch::if_enabled
                                      : locate::Locator::PlaneViewSearch::skip);
        whole_misses = r.found ? 0 : whole_misses + 1;
      } else if (redetect) {
        tracked_pairs = 0;
        r = m.deps.locator->redetect(f->left, f->right, last);
      } else {
        ++tracked_pairs;
        r = m.deps.locator->track(f->left, f->right, last);
      }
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
    // Tracking: the next pair starts from this one's instances, each face aligned where its
    // pose puts it, then the features around them only (nothing found brings back the whole
    // image on the pair after).
    last.clear();
    if (m.cfg.daemon.track && r.found) last = r.instances;
    m.on_result(*f, r);
  }
  {
    std::lock_guard<std::mutex> lk(m.cmd_mu);
    m.accepting = false;
    for (PendingCommand& c : m.cmds) c.reply.set_value({false, "the cell has stopped"});
    m.cmds.clear();
  }
  m.publish_status();
  cap.stop();
  m.cap = nullptr;
  m.queue = nullptr;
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
