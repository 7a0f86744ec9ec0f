// The daemon end to end over the real serial protocol: the sim camera, the locator, armfw-emu.
// A grasp completes; a camera that stops is reported and reopened; a serial link that is cut
// mid-grasp and restored on the same device path is reconnected and the part grasped.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "../link/emu_fixture.hpp"
#include "daemon/cell_daemon.hpp"
#include "daemon/emulator_process.hpp"
#include "sim/demo_cell.hpp"
#include "sim/sim_stereo_source.hpp"
#include "sim_cell_fixture.hpp"
#include "test_data.hpp"

namespace fs = std::filesystem;
using namespace sg::daemon;
using sg::test::Cell;
using namespace std::chrono_literals;

namespace {

std::string read_file(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

bool wait_for_text(const fs::path& log, const std::string& text, std::chrono::seconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    if (read_file(log).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("sg-daemon-" + std::to_string(::getpid()) + "-" + name);
}

}  // namespace

TEST(DaemonCell, SimCameraAndEmulatorCompleteAGraspOverTheLink) {
  const Cell c(5);
  EmulatorProcess emu(sg::test::bin_path("armfw-emu").string());
  CellConfig cfg;
  cfg.cell.cycles = 1;
  JsonLog log(temp_file("grasp.jsonl").string());
  std::atomic<bool> stop{false};
  CellDaemon d(cfg, c.deps(emu.port()), log);
  const RunReport r = d.run(stop);
  ASSERT_TRUE(r.fatal.empty()) << r.fatal;
  ASSERT_EQ(r.succeeded, 1) << (r.grasps.empty() ? "no grasp" : r.grasps.back().reason);
  const GraspRecord& g = r.grasps.back();
  // The part the daemon acted on is where the simulator put it.
  EXPECT_LT(cv::norm(g.T_base_obj.translation() - c.T_base_part().translation()), 0.003);
  // The arm ran the whole sequence and ended the retreat above the grasp point, gripper closed.
  EXPECT_EQ(g.final_telemetry.phase, armlink_MotionPhase_PHASE_DONE);
  EXPECT_TRUE(g.final_telemetry.gripper_closed);
  const cv::Vec3d tcp(g.final_telemetry.tcp.position.x, g.final_telemetry.tcp.position.y,
                      g.final_telemetry.tcp.position.z);
  const cv::Vec3d above = g.T_base_tcp.translation() + cv::Vec3d(0, 0, cfg.cell.retreat_m);
  EXPECT_LT(cv::norm(tcp - above), 2e-3);
  std::vector<std::string> seen;
  for (const auto& p : g.phases) seen.push_back(p.phase);
  EXPECT_NE(std::find(seen.begin(), seen.end(), "approach"), seen.end());
  EXPECT_NE(std::find(seen.begin(), seen.end(), "grip"), seen.end());
  EXPECT_GT(r.metrics["locate"]["n"].get<int>(), 2);
  fs::remove(temp_file("grasp.jsonl"));
}

TEST(DaemonCell, CameraThatStopsIsReportedReopenedAndTheCellCarriesOn) {
  const Cell c(1);
  EmulatorProcess emu(sg::test::bin_path("armfw-emu").string());
  CellConfig cfg;
  cfg.cell.cycles = 2;
  cfg.cell.stable_position_m = 0.006;  // this test is about the camera, not the pose accuracy
  cfg.cell.stable_rotation_deg = 4.0;
  cfg.daemon.camera_timeout_s = 0.3;
  const fs::path logf = temp_file("camera.jsonl");
  fs::remove(logf);
  JsonLog log(logf.string());
  std::atomic<bool> stop{false};
  CellDaemon d(cfg, c.deps(emu.port(), /*max_frames=*/4), log);  // hangs after 4 frames
  const RunReport r = d.run(stop);
  ASSERT_TRUE(r.fatal.empty()) << r.fatal;
  EXPECT_EQ(r.succeeded, 2);
  EXPECT_GE(r.camera_stalls, 1);
  EXPECT_GE(r.camera_reopens, 1);
  const std::string text = read_file(logf);
  EXPECT_NE(text.find("\"event\":\"camera_stalled\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"event\":\"camera_reopened\""), std::string::npos) << text;
  fs::remove(logf);
}

TEST(DaemonCell, SerialLinkCutMidGraspAndRestoredIsReconnected) {
  const Cell c(5);
  const fs::path link = temp_file("arm-link");
  const fs::path logf = temp_file("link.jsonl");
  fs::remove(link);
  fs::remove(logf);
  CellConfig cfg;
  cfg.cell.cycles = 1;
  cfg.link.reconnect_max_s = 0.5;
  JsonLog log(logf.string());
  std::atomic<bool> stop{false};
  // The device is not there when the daemon starts: it keeps retrying.
  CellDaemon d(cfg, c.deps(link.string()), log);
  RunReport r;
  std::thread daemon([&] { r = d.run(stop); });
  ASSERT_TRUE(wait_for_text(logf, "\"event\":\"link_down\"", 60s));
  auto emu = std::make_unique<EmulatorProcess>(sg::test::bin_path("armfw-emu").string());
  fs::create_symlink(emu->port(), link);
  // Cut the line while the arm runs the grasp sequence.
  const bool sent = wait_for_text(logf, "\"event\":\"grasp_sent\"", 120s);
  emu.reset();
  ASSERT_TRUE(wait_for_text(logf, "\"event\":\"link_lost\"", 30s)) << read_file(logf);
  // A new controller on the same device path.
  emu = std::make_unique<EmulatorProcess>(sg::test::bin_path("armfw-emu").string());
  fs::remove(link);
  fs::create_symlink(emu->port(), link);
  const bool finished = wait_for_text(logf, "\"event\":\"stop\"", 180s);
  if (!finished) stop = true;
  daemon.join();
  EXPECT_TRUE(sent);
  ASSERT_TRUE(finished) << read_file(logf);
  EXPECT_EQ(r.succeeded, 1) << read_file(logf);
  EXPECT_GE(r.link_losses, 1);
  EXPECT_GE(r.link_connects, 2);
  fs::remove(link);
  fs::remove(logf);
}

// The last line of `text` (without its newline).
std::string last_line(const std::string& text) {
  std::string last = text.substr(0, text.size() - 1);
  return last.substr(last.rfind('\n') + 1);
}

// The number after `label` in the demo's report ("   position error       0.197 mm ...").
double reported(const std::string& text, const std::string& label) {
  const size_t at = text.find(label);
  if (at == std::string::npos) return -1;
  return std::stod(text.substr(at + label.size()));
}

TEST(DaemonCell, DemoEndsWithTheGraspLineAndItsExitStatusAgrees) {
  const fs::path out = temp_file("demo");
  fs::remove_all(out);
  std::string text;
  const int st = sg::test::run_cli("demo --seed 2 --out " + out.string() + " 2>/dev/null", &text);
  ASSERT_FALSE(text.empty());
  // Seed 2 puts the part in plain view: the grasp succeeds within the demo's own targets.
  EXPECT_EQ(last_line(text), "grasp: succeeded") << text;
  EXPECT_EQ(st, 0) << text;
  // The measured pose is printed next to the truth, with the errors, and the image is written.
  EXPECT_NE(text.find("   measured ("), std::string::npos) << text;
  EXPECT_NE(text.find("   truth    ("), std::string::npos) << text;
  const double pos_mm = reported(text, "position error"),
               rot_deg = reported(text, "orientation error");
  EXPECT_GE(pos_mm, 0.0) << text;
  EXPECT_LE(pos_mm, 1.0) << text;
  EXPECT_GE(rot_deg, 0.0) << text;
  EXPECT_LE(rot_deg, 0.5) << text;
  EXPECT_TRUE(fs::is_regular_file(out / "annotated.png"));
  EXPECT_NE(read_file(out / "demo-log.jsonl").find("\"event\":\"grasp_sent\""), std::string::npos);
  fs::remove_all(out);

  // Without an armfw-emu next to the program there is no arm: the last line says why and the
  // exit status is not 0.
  const fs::path lonely = temp_file("demo-no-emu");
  fs::remove_all(lonely);
  fs::create_directories(lonely / "bin");
  fs::create_directories(lonely / "share/stereograsp");
  fs::copy_file(sg::test::bin_path("stereograsp"), lonely / "bin/stereograsp");
  // The program's own assets, where an installed one has them (its prefix's share/).
  fs::create_directory_symlink(sg::test::bin_path("stereograsp").parent_path().parent_path() /
                                   "share/stereograsp/textures",
                               lonely / "share/stereograsp/textures");
  std::string failed;
  FILE* p = popen(((lonely / "bin/stereograsp").string() + " demo --seed 2 --out " +
                   (lonely / "out").string() + " 2>/dev/null")
                      .c_str(),
                  "r");
  ASSERT_NE(p, nullptr);
  char buf[512];
  while (size_t n = fread(buf, 1, sizeof buf, p)) failed.append(buf, n);
  const int fst = pclose(p);
  ASSERT_FALSE(failed.empty());
  const std::string fl = last_line(failed);
  EXPECT_EQ(fl.rfind("grasp: failed (", 0), 0u) << failed;
  EXPECT_EQ(fl.back(), ')') << failed;
  EXPECT_TRUE(WIFEXITED(fst) && WEXITSTATUS(fst) != 0) << failed;
  fs::remove_all(lonely);
}
