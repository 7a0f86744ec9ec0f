// `stereograsp run` on the sim cell (tools/cell-sim) with armfw-emu and the web view, for the
// web tests: a cell.yaml in a temporary folder, the daemon started with --web, its URL read from
// the `web: http://ADDR:PORT/` line, an HTTP client to it.
#pragma once

#include <httplib.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "test_data.hpp"

namespace sg::test {

struct WebTempDir {
  std::filesystem::path path;
  explicit WebTempDir(const std::string& tag) {
    path = std::filesystem::temp_directory_path() /
           ("sg-web-" + tag + "-" + std::to_string(::getpid()));
    std::filesystem::create_directories(path);
  }
  ~WebTempDir() { std::filesystem::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return (path / name).string();
  }
};

// The sim cell's config with `extra` top-level blocks (e.g. a web: block); the cell waits
// stopped (autostart 0) unless `autostart`, so the arm stays still and frames keep coming.
inline std::string sim_cell_yaml(const std::string& extra, bool autostart = false,
                                 const std::string& calibration = "") {
  const std::string d = source_path("tools/cell-sim").string();
  const std::string calib = calibration.empty() ? d + "/stereo_calibration.yaml" : calibration;
  return "%YAML:1.0\n---\ncamera:\n  backend: \"sim\"\n  width: 640\n  height: 480\n  seed: 1\n"
         "arm_file: \"" +
         source_path("firmware/arms/desktop6.yaml").string() +
         "\"\n"
         "calibration: \"" +
         calib +
         "\"\n"
         "handeye: \"" +
         d +
         "/handeye.yaml\"\n"
         "model: \"" +
         d +
         "/workpiece.yaml.gz\"\n"
         "cell:\n  autostart: " +
         (autostart ? "1" : "0") +
         "\n"
         "daemon:\n  status_period_s: 0.5\n" +
         extra;
}

struct WebCell {
  std::unique_ptr<ChildProcess> proc;
  std::string url;  // http://127.0.0.1:PORT/
  int port = 0;

  // Starts the daemon; `web` is the --web argument ("" = from the config).
  WebCell(const std::string& config, const std::string& web, const std::string& log) {
    std::vector<std::string> a{
        bin_path("stereograsp").string(), "run", "--config", config, "--emulator", "--log", log};
    if (!web.empty()) {
      a.push_back("--web");
      a.push_back(web);
    }
    proc = std::make_unique<ChildProcess>(a);
    for (int i = 0; i < 20 && url.empty(); ++i) {
      const std::string line = proc->read_line(std::chrono::seconds(30));
      if (line.rfind("web: ", 0) == 0) url = line.substr(5);
      if (line.empty()) break;
    }
    if (url.empty()) throw std::runtime_error("stereograsp run printed no `web:` line");
    const size_t colon = url.rfind(':');
    port = std::stoi(url.substr(colon + 1));
  }
  ~WebCell() {
    proc->signal(SIGINT);
    if (proc->wait(std::chrono::seconds(15)) < 0) proc->signal(SIGKILL);
  }
  std::unique_ptr<httplib::Client> client() const {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", port);
    c->set_connection_timeout(5, 0);
    c->set_read_timeout(15, 0);
    return c;
  }
};

inline bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds limit,
                       std::chrono::milliseconds step = std::chrono::milliseconds(200)) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    if (pred()) return true;
    std::this_thread::sleep_for(step);
  }
  return pred();
}

}  // namespace sg::test
