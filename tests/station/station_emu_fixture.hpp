// Starts station-emu on a new pseudo-terminal (optionally with a camera socket and extra
// arguments) and connects the typed client to it.
#pragma once

#include <unistd.h>

#include <memory>
#include <string>
#include <vector>

#include "child_process.hpp"
#include "station/total_station.hpp"
#include "test_data.hpp"

namespace sg::test {

struct StationEmu {
  std::unique_ptr<ChildProcess> proc;
  std::string port;
  std::string camera_socket;

  explicit StationEmu(std::vector<std::string> args = {}, bool camera = false) {
    std::vector<std::string> a{bin_path("station-emu").string()};
    if (camera) {
      camera_socket = "/tmp/sg-station-cam-" + std::to_string(::getpid()) + "-" +
                      std::to_string(counter()++) + ".sock";
      a.insert(a.end(), {"--camera-socket", camera_socket});
    }
    a.insert(a.end(), args.begin(), args.end());
    proc = std::make_unique<ChildProcess>(a);
    port = proc->read_line();
    if (port.empty()) throw std::runtime_error("station-emu printed no pty path");
  }
  ~StationEmu() {
    proc.reset();  // SIGKILL: the emulator cannot remove its socket itself
    if (!camera_socket.empty()) ::unlink(camera_socket.c_str());
  }
  StationEmu(const StationEmu&) = delete;
  StationEmu& operator=(const StationEmu&) = delete;
  static int& counter() {
    static int n = 0;
    return n;
  }
};

// Collects the client's log lines.
struct LogCapture {
  std::shared_ptr<std::vector<std::string>> lines = std::make_shared<std::vector<std::string>>();
  station::ClientOptions options(double timeout_scale = 1.0) const {
    station::ClientOptions o;
    auto l = lines;
    o.log = [l](const std::string& s) { l->push_back(s); };
    o.timeout_scale = timeout_scale;
    return o;
  }
};

// Runs the stereograsp CLI; returns its exit status and captures stdout (and, separately,
// stderr when asked).
inline int run_stereograsp(const std::string& args, std::string* out, std::string* err = nullptr) {
  const std::string errfile = "/tmp/sg-station-cli-" + std::to_string(::getpid()) + ".err";
  const std::string cmd = bin_path("stereograsp").string() + " " + args + " 2>" + errfile;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  std::string o;
  char buf[512];
  while (size_t n = fread(buf, 1, sizeof buf, p)) o.append(buf, n);
  const int st = pclose(p);
  if (out) *out = o;
  if (err) {
    err->clear();
    if (FILE* f = fopen(errfile.c_str(), "r")) {
      while (size_t n = fread(buf, 1, sizeof buf, f)) err->append(buf, n);
      fclose(f);
    }
  }
  ::unlink(errfile.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace sg::test
