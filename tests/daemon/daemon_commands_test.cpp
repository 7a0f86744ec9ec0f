// The daemon's commands (start, stop, estop, reset, model) and what its observers are told,
// against the sim camera and the real firmware core in armfw-emu over the serial protocol.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <thread>

#include "daemon/cell_daemon.hpp"
#include "daemon/emulator_process.hpp"
#include "pose_json_check.hpp"
#include "recording_observer.hpp"
#include "sim_cell_fixture.hpp"
#include "test_data.hpp"

namespace fs = std::filesystem;
using namespace sg::daemon;
using namespace std::chrono_literals;
using sg::test::Cell;
using sg::test::RecordingObserver;

namespace {

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("sg-daemon-cmd-" + std::to_string(::getpid()) + "-" + name);
}

CommandReply ask(CellDaemon& d, const std::string& cmd) {
  std::future<CommandReply> f = d.command(cmd);
  if (f.wait_for(10s) != std::future_status::ready) return {false, "no reply in 10 s"};
  return f.get();
}

// Counts the pairs located, and those that extracted features (the whole image, not the last
// pose alone).
struct FrameCounter : sg::daemon::CellObserver {
  std::mutex mu;
  int pairs = 0, with_features = 0;
  void on_frame(const sg::daemon::FrameEvent& e) override {
    std::lock_guard<std::mutex> lk(mu);
    ++pairs;
    if (e.result && e.result->features > 0) ++with_features;
  }
};

struct Running {
  Cell cell;
  EmulatorProcess emu;
  CellConfig cfg;
  JsonLog log;
  std::shared_ptr<RecordingObserver> obs = std::make_shared<RecordingObserver>();
  std::shared_ptr<FrameCounter> frames = std::make_shared<FrameCounter>();
  std::atomic<bool> stop{false};
  std::unique_ptr<CellDaemon> daemon;
  RunReport report;
  std::thread thread;

  Running(uint64_t seed, bool autostart, int cycles, int redetect_every = 150)
      : cell(seed),
        emu(sg::test::bin_path("armfw-emu").string()),
        log(temp_file("log.jsonl").string()) {
    cfg.daemon.redetect_every = redetect_every;
    cfg.cell.autostart = autostart;
    cfg.cell.cycles = cycles;
    cfg.daemon.status_period_s = 0.2;
    CellDeps deps = cell.deps(emu.port());
    deps.observers.push_back(obs);
    deps.observers.push_back(frames);
    daemon = std::make_unique<CellDaemon>(cfg, std::move(deps), log);
    thread = std::thread([this] { report = daemon->run(stop); });
  }
  ~Running() {
    stop = true;
    if (thread.joinable()) thread.join();
    fs::remove(temp_file("log.jsonl"));
  }
  // A grasp's outcome: succeeded, or failed for the last time (a failed attempt that the cell
  // retries is an event too, with "final": false; on a loaded machine a step can time out once).
  bool decided() const {
    for (const auto& e : obs->events()) {
      const std::string name = e.value("event", "");
      if (name == "grasp_succeeded" || (name == "grasp_failed" && e.value("final", true)))
        return true;
    }
    return false;
  }
  RunReport finish(std::chrono::seconds limit) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until && !decided())
      std::this_thread::sleep_for(50ms);
    stop = true;
    thread.join();
    return report;
  }
};

std::string arm_state(const RecordingObserver& o) {
  const auto s = o.statuses();
  for (auto it = s.rbegin(); it != s.rend(); ++it)
    if ((*it)["arm"].is_object()) return (*it)["arm"].value("state", "");
  return "";
}

}  // namespace

// While tracking, every daemon.redetect_every-th pair is the whole image as well (a part that
// came into view would be found): with 3, a still part is tracked from its last pose (the pose
// published stays the tracked one) and one pair in four extracts features.
TEST(DaemonCommands, TrackingSearchesTheWholeImageEveryRedetectPairs) {
  Running r(5, /*autostart=*/false, /*cycles=*/1, /*redetect_every=*/3);
  RecordingObserver& o = *r.obs;
  ASSERT_TRUE(o.wait([](const auto& x) { return x.poses().size() >= 12; }, 60s))
      << "no poses while stopped";
  int from_last_pose = 0;
  for (const auto& q : o.poses()) from_last_pose += q["found_by"] == "last_pose" ? 1 : 0;
  EXPECT_GE(from_last_pose, 10);  // all but the first
  std::lock_guard<std::mutex> lk(r.frames->mu);
  const int pairs = r.frames->pairs, whole = r.frames->with_features;
  EXPECT_GE(pairs, 12);
  // The first pair, then one in every 4 (3 tracked, then the whole image as well).
  EXPECT_GE(whole, 1 + (pairs - 1) / 4 - 1) << pairs << " pairs";
  EXPECT_LE(whole, 1 + (pairs - 1) / 4 + 2) << pairs << " pairs";
}

TEST(DaemonCommands, StoppedCellLocatesButNeverGraspsUntilStartAndEstopNeedsReset) {
  Running r(5, /*autostart=*/false, /*cycles=*/1);
  RecordingObserver& o = *r.obs;
  // Stopped from the start: poses are published, no grasp is started.
  ASSERT_TRUE(o.wait([](const auto& x) { return x.poses().size() >= 5; }, 30s))
      << "no poses while stopped";
  EXPECT_EQ(o.last_state(), "stopped");
  EXPECT_FALSE(o.has_event("grasp_started"));
  // Tracking (daemon.track 1): the part stands still, so after the first pose the next pairs
  // come from the last pose, without features.
  int from_last_pose = 0;
  for (const auto& q : o.poses()) from_last_pose += q["found_by"] == "last_pose" ? 1 : 0;
  EXPECT_GE(from_last_pose, 3);
  const auto p = o.poses().back();
  EXPECT_EQ(p["camera"]["position"].size(), 3u);
  EXPECT_EQ(p["base"]["quaternion"].size(), 4u);
  sg::test::expect_pose_evidence(p, 10);
  EXPECT_LT(p["sigma_position_m"][2].get<double>(), 0.01);

  const CommandReply bad = ask(*r.daemon, "jump");
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.message.find("unknown command 'jump'"), std::string::npos) << bad.message;
  const CommandReply nomodel = ask(*r.daemon, "model other");
  EXPECT_FALSE(nomodel.ok) << nomodel.message;

  // E-stop reaches the controller; start is refused until reset.
  const CommandReply es = ask(*r.daemon, "estop");
  ASSERT_TRUE(es.ok) << es.message;
  EXPECT_TRUE(o.wait([](const auto& x) { return arm_state(x) == "estop"; }, 5s)) << arm_state(o);
  EXPECT_EQ(o.last_state(), "estop");
  const CommandReply st = ask(*r.daemon, "start");
  EXPECT_FALSE(st.ok);
  EXPECT_NE(st.message.find("reset first"), std::string::npos) << st.message;
  const CommandReply rs = ask(*r.daemon, "reset");
  ASSERT_TRUE(rs.ok) << rs.message;
  EXPECT_TRUE(o.wait([](const auto& x) { return arm_state(x) != "estop"; }, 5s));
  EXPECT_FALSE(o.has_event("grasp_started"));

  // Start: the part is grasped, the events say so in order.
  ASSERT_TRUE(ask(*r.daemon, "start").ok);
  const RunReport rep = r.finish(90s);
  std::string failures;
  for (const auto& e : o.events())
    if (e.value("event", "") == "grasp_failed") failures += " [" + e.value("reason", "") + "]";
  ASSERT_EQ(rep.succeeded, 1) << (rep.grasps.empty() ? "no grasp" : rep.grasps.back().reason)
                              << "; failed attempts:" << failures;
  std::vector<std::string> names;
  for (const auto& e : o.events()) names.push_back(e.value("event", ""));
  const auto started = std::find(names.begin(), names.end(), "grasp_started");
  const auto done = std::find(names.begin(), names.end(), "grasp_succeeded");
  ASSERT_NE(started, names.end());
  EXPECT_LT(started, done);
  // While the sequence ran, statuses kept coming with the arm moving in them.
  int moving = 0;
  for (const auto& status : o.statuses())
    moving += status.value("state", "") == "monitor" && status["arm"].is_object() &&
              status["arm"].value("state", "") == "moving";
  EXPECT_GE(moving, 2);
  // After the run a command is refused, not queued forever.
  const CommandReply late = ask(*r.daemon, "start");
  EXPECT_FALSE(late.ok);
  EXPECT_NE(late.message.find("not running"), std::string::npos) << late.message;
}

TEST(DaemonCommands, StopDuringAGraspStopsTheArmAndNoNewGraspStarts) {
  Running r(1, /*autostart=*/true, /*cycles=*/0);
  RecordingObserver& o = *r.obs;
  ASSERT_TRUE(o.wait([](const auto& x) { return x.has_event("grasp_started"); }, 60s));
  const CommandReply s = ask(*r.daemon, "stop");
  ASSERT_TRUE(s.ok) << s.message;
  ASSERT_TRUE(o.wait([](const auto& x) { return x.has_event("grasp_failed"); }, 5s));
  nlohmann::json failed;
  for (const auto& e : o.events())
    if (e.value("event", "") == "grasp_failed") failed = e;
  EXPECT_EQ(failed.value("reason", ""), "stopped: by command");
  EXPECT_TRUE(o.wait([](const auto& x) { return arm_state(x) == "stopped"; }, 5s)) << arm_state(o);
  EXPECT_FALSE(o.has_event("grasp_succeeded"));
  // Nothing moves for the next second and no grasp starts.
  const size_t starts_before = [&] {
    size_t n = 0;
    for (const auto& e : o.events()) n += e.value("event", "") == "grasp_started";
    return n;
  }();
  std::this_thread::sleep_for(1500ms);
  size_t starts = 0;
  for (const auto& e : o.events()) starts += e.value("event", "") == "grasp_started";
  EXPECT_EQ(starts, starts_before);
  EXPECT_EQ(o.last_state(), "stopped");
  EXPECT_EQ(arm_state(o), "stopped");
}
