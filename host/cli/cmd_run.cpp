// `stereograsp run`: the vision daemon (host/daemon/cell_daemon.hpp) on a cell config.
//   stereograsp run --config cell.yaml [--port DEV | --emulator] [--cycles N] [--log FILE]
//                   [--seed N] [--web ADDR:PORT] [--mqtt HOST:PORT --cell NAME] [--json]
// Status lines on stdout, the structured log (one JSON object per line) on stderr or --log.
// Runs until SIGINT/SIGTERM, or until --cycles grasps are over. Exit status: 0 all grasps
// succeeded (or stopped by a signal), 1 a grasp failed, 2 bad config, 3 the cell could not run
// (missing camera). The web view (host/web, docs/web.md) serves when web.listen or --web is set;
// its first line on stdout is `web: http://ADDR:PORT/`.
#include <nlohmann/json.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "command.hpp"
#include "daemon/cell_config.hpp"
#include "daemon/cell_daemon.hpp"
#include "daemon/cell_setup.hpp"
#include "daemon/emulator_process.hpp"
#include "plant/plant_bridge.hpp"
#include "sim/sim_camera_backend.hpp"
#include "web/web_server.hpp"

namespace {

std::atomic<bool> g_stop{false};  // set by SIGINT/SIGTERM
void on_signal(int) {
  g_stop = true;
}

struct RunArgs {
  std::string config, port, log, web;
  std::string mqtt, cell;  // plant bridge: override mqtt.broker / mqtt.cell
  bool emulator = false, json = false;
  int cycles = -1;
  int seed = -1;
};

nlohmann::json report_json(const sg::daemon::RunReport& r) {
  nlohmann::json g = nlohmann::json::array();
  for (const auto& x : r.grasps) {
    const cv::Vec3d p = x.T_base_obj.translation();
    g.push_back({{"ok", x.ok},
                 {"reason", x.reason},
                 {"object_base", {p[0], p[1], p[2]}},
                 {"stabilise_s", x.stabilise_s},
                 {"sequence_s", x.sequence_s}});
  }
  return {{"succeeded", r.succeeded},
          {"failed", r.failed},
          {"grasps", g},
          {"frames_captured", r.frames_captured},
          {"frames_processed", r.frames_processed},
          {"frames_dropped", r.frames_dropped},
          {"seconds", r.seconds},
          {"fps", r.processed_fps()},
          {"camera_stalls", r.camera_stalls},
          {"camera_reopens", r.camera_reopens},
          {"link_losses", r.link_losses},
          {"link_connects", r.link_connects},
          {"metrics", r.metrics},
          {"fatal", r.fatal}};
}

void run(const RunArgs& a) {
  sg::daemon::CellConfig cfg;
  try {
    cfg = sg::daemon::load_cell_config(a.config);
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  if (a.cycles >= 0) cfg.cell.cycles = a.cycles;
  if (!a.log.empty()) cfg.daemon.log = a.log;
  if (a.seed >= 0) cfg.camera.seed = a.seed;
  if (!a.mqtt.empty()) cfg.mqtt.broker = a.mqtt;
  if (!a.cell.empty()) cfg.mqtt.cell = a.cell;
  std::unique_ptr<sg::daemon::EmulatorProcess> emu;
  std::string port = a.port.empty() ? cfg.link.port : a.port;
  if (a.emulator) {
    try {
      emu = std::make_unique<sg::daemon::EmulatorProcess>(
          sg::daemon::sibling_executable("armfw-emu"));
    } catch (const std::exception& e) {
      throw sg::cli::Failure(e.what(), 3);
    }
    port = emu->port();
  }
  if (port.empty())
    throw sg::cli::Failure(a.config + ": link.port is empty (give --port DEV or --emulator)", 2);
  sg::daemon::CellDeps deps;
  try {
    // The `sim` backend renders the demo cell through this cell's calibration and hand-eye.
    deps = sg::daemon::load_cell(
        cfg, port, [](const auto& calib, const cv::Affine3d& T_base_cam, const auto& c) {
          return sg::camera::ExtraBackends{
              {"sim", sg::sim::sim_camera_backend(calib, T_base_cam, c.sim_max_frames)}};
        });
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  deps.status_line = !a.json;
  std::unique_ptr<sg::daemon::JsonLog> log;
  try {
    log = std::make_unique<sg::daemon::JsonLog>(cfg.daemon.log);
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  for (const std::string& w : deps.setup_warnings) log->warn("setup", {{"message", w}});
  // The plant bridge (host/plant): an observer of the daemon, commanded from the broker.
  std::shared_ptr<sg::plant::PlantBridge> bridge;
  if (!cfg.mqtt.broker.empty()) {
    try {
      bridge =
          std::make_shared<sg::plant::PlantBridge>(cfg.mqtt, sg::plant::PlantOptions{}, log.get());
    } catch (const std::exception& e) {
      throw sg::cli::Failure(std::string("mqtt: ") + e.what(), 2);
    }
    deps.observers.push_back(bridge);
  }
  std::shared_ptr<sg::web::WebServer> web;
  if (!a.web.empty() || !cfg.web.listen.empty()) {
    try {
      web = std::make_shared<sg::web::WebServer>(sg::web::web_options(cfg, deps, a.web));
    } catch (const sg::web::WebConfigError& e) {
      throw sg::cli::Failure(e.what(), 2);
    } catch (const std::exception& e) {
      throw sg::cli::Failure(e.what(), 3);
    }
    deps.observers.push_back(web);
    log->add_sink([web](const nlohmann::json& j) { web->on_log(j); });
    // With --json stdout carries only the report: the line goes to stderr then.
    std::FILE* out = a.json ? stderr : stdout;
    std::fprintf(out, "web: %s\n", web->url().c_str());
    std::fflush(out);
  }
  g_stop = false;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  sg::daemon::CellDaemon daemon(cfg, std::move(deps), *log);
  if (bridge)
    bridge->set_command_handler([&daemon](const std::string& c) { return daemon.command(c); });
  if (web) web->start([&daemon](const std::string& c) { return daemon.command(c); });
  const sg::daemon::RunReport r = daemon.run(g_stop);
  if (web) web->stop();
  if (bridge) bridge->stop();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (a.json) std::printf("%s\n", report_json(r).dump(2).c_str());
  if (!r.fatal.empty()) throw sg::cli::Failure(r.fatal, 3);
  if (r.failed > 0) {
    const std::string why = r.grasps.empty() ? "" : r.grasps.back().reason;
    throw sg::cli::Failure(std::to_string(r.failed) + " grasp(s) failed, last: " + why, 1);
  }
}

void add_run(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  auto* c = app.add_subcommand("run", "Run the vision daemon on a cell config (cameras -> grasps)");
  c->group("Cell");
  c->footer(
      "Camera backends (cell.yaml `camera:`; every relative path is taken from the folder of the "
      "file): libcamera, v4l2, sim, and files: camera.path is a folder of pairs named "
      "left<name> / right<name> (the prefixes are camera.left / camera.right, default left / "
      "right), e.g. left0001.png + right0001.png, or a side-by-side video.");
  c->add_option("--config", a->config, "cell config YAML (see host/daemon/cell_config.hpp)")
      ->required();
  c->add_option("--port", a->port, "serial device of the arm controller (overrides link.port)");
  c->add_flag("--emulator", a->emulator, "start armfw-emu (next to this program) and use it");
  c->add_option("--cycles", a->cycles, "exit after this many grasps (overrides cell.cycles)")
      ->check(CLI::Range(0, 1000000));
  c->add_option("--log", a->log, "structured log file (overrides daemon.log; default stderr)");
  c->add_option("--seed", a->seed, "scene seed of the sim camera (overrides camera.seed)")
      ->check(CLI::Range(0, 1 << 30));
  c->add_option("--web", a->web,
                "serve the web view on ADDR:PORT, port 0 = a free one (overrides web.listen)");
  c->add_option("--mqtt", a->mqtt, "plant broker HOST:PORT (overrides mqtt.broker; docs/plant.md)");
  c->add_option("--cell", a->cell, "this cell's name on the broker (overrides mqtt.cell)");
  c->add_flag("--json", a->json, "print the run report as JSON instead of status lines");
  c->callback([a] { run(*a); });
}

}  // namespace

SG_CLI_COMMAND(run, add_run);
