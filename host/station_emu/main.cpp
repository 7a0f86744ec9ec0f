// station-emu — a simulated robotic total station speaking GeoCOM on a pseudo-terminal.
//
//   station-emu                      creates a pty, prints its path as the first line of stdout
//   station-emu --port /dev/X        uses an existing serial device instead
//   station-emu --baud 115200        paces both directions as a UART at that rate would
//   station-emu --scene scene.yaml   instrument and scene (emu_config.hpp; defaults: a TS16 and
//                                    a target on a rail 10 m away)
//   station-emu --camera-socket S    serves the overview camera on the Unix socket S
//   station-emu --seed N             seeds the angle, EDM and image noise
//   station-emu --inject 9027:8704:1 the next call of RPC 9027 answers 8704 (tests)
// The protocol and the instrument model are in docs/geocom.md.
#include <CLI/CLI.hpp>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <mutex>

#include "camera_server.hpp"
#include "emu_config.hpp"
#include "emu_scene.hpp"
#include "instrument.hpp"
#include "line_pacer.hpp"
#include "serial_port.hpp"
#include "station/line_splitter.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

bool parse_injection(const std::string& s, int& rpc, sg::station_emu::Injection& inj) {
  int a = 0, b = 0, c = -1;
  char tail = 0;
  const int n = std::sscanf(s.c_str(), "%d:%d:%d%c", &a, &b, &c, &tail);
  if (n != 2 && n != 3) return false;
  if (a < 0 || b < 0 || (n == 3 && c < 1)) return false;
  rpc = a;
  inj = {b, n == 3 ? c : -1};
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"station-emu — a simulated robotic total station (GeoCOM) on a pseudo-terminal"};
  std::string port, scene_file, camera_socket;
  int baud = 0;
  uint64_t seed = 1;
  bool log = false;
  std::vector<std::string> injections;
  app.add_option("--port", port, "serial device to use instead of a new pseudo-terminal");
  app.add_option("--baud", baud,
                 "pace the line like a UART at this baud rate (0 = as fast as the pty)")
      ->check(CLI::Range(0, 4000000));
  app.add_option("--scene", scene_file, "instrument and scene (YAML, see docs/geocom.md)");
  app.add_option("--camera-socket", camera_socket,
                 "serve the overview camera on this Unix-domain socket");
  app.add_option("--seed", seed, "seed of the angle, distance and image noise");
  app.add_option("--inject", injections,
                 "RPC:RC[:COUNT]: answer RC to the next COUNT (default all) calls of RPC");
  app.add_flag("--log", log, "log requests and replies to stderr");
  CLI11_PARSE(app, argc, argv);

  using namespace sg::station_emu;
  EmuConfig cfg;
  try {
    if (!scene_file.empty()) cfg = load_emu_config(scene_file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "station-emu: %s\n", e.what());
    return 1;
  }
  const EmuScene scene(cfg);
  Instrument instrument(scene, seed);
  for (const std::string& s : injections) {
    int rpc = 0;
    Injection inj;
    if (!parse_injection(s, rpc, inj)) {
      std::fprintf(stderr, "station-emu: --inject %s: expected RPC:RC[:COUNT]\n", s.c_str());
      return 2;
    }
    instrument.inject(rpc, inj);
  }

  // The pointing the camera thread reads; the main loop publishes it every step.
  std::mutex mu;
  Pointing pointing{0, instrument.hz(), instrument.v()};
  std::unique_ptr<OverviewCamera> camera;
  std::unique_ptr<CameraServer> camera_server;
  if (!camera_socket.empty()) {
    try {
      camera = std::make_unique<OverviewCamera>(scene);
      camera_server = std::make_unique<CameraServer>(
          camera_socket, *camera, cfg.edm,
          [&] {
            std::lock_guard<std::mutex> lk(mu);
            return pointing;
          },
          seed + 1);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "station-emu: %s\n", e.what());
      return 1;
    }
  }

  auto serial =
      port.empty() ? armfw::emu::SerialEnd::open_pty() : armfw::emu::SerialEnd::open_device(port);
  if (!serial.ok()) {
    std::fprintf(stderr, "station-emu: %s\n", serial.error().c_str());
    return 1;
  }
  std::printf("%s\n", serial.path().c_str());
  std::fflush(stdout);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  armfw::emu::LinePacer rx_line(baud), tx_line(baud);
  sg::station::LineSplitter lines(512);
  std::deque<std::string> queue;  // requests waiting while a call is being answered
  constexpr size_t kMaxQueued = 64;
  const int64_t t0 = now_ns();
  auto seconds = [&] { return double(now_ns() - t0) * 1e-9; };
  auto send = [&](const std::string& reply) {
    if (log) std::fprintf(stderr, "station-emu: t=%.3f -> %s", seconds(), reply.c_str());
    const auto* b = reinterpret_cast<const uint8_t*>(reply.data());
    if (tx_line.enabled()) {
      tx_line.push(b, reply.size(), now_ns());
    } else {
      serial.write_all(b, reply.size());
    }
  };
  auto take = [&](const uint8_t* b, size_t n) {
    for (const sg::station::Line& l : lines.push(b, n)) {
      // A bare LF (the request's leading one) only clears the input: what came before it was
      // an unfinished line and is dropped, as on the instrument.
      if (!l.had_cr || l.overlong || l.text.empty()) continue;
      if (queue.size() >= kMaxQueued) {  // a flood while a call is under way: drop, like a UART
        if (log) std::fprintf(stderr, "station-emu: input queue full, dropped a request\n");
        continue;
      }
      queue.push_back(l.text);
    }
  };

  uint8_t buf[512];
  while (!g_stop) {
    for (size_t n; (n = serial.read_some(buf, sizeof buf)) > 0;) {
      if (rx_line.enabled()) {
        rx_line.push(buf, n, now_ns());
      } else {
        take(buf, n);
      }
    }
    if (rx_line.enabled())
      for (size_t n; (n = rx_line.pop(now_ns(), buf, sizeof buf)) > 0;) take(buf, n);
    const double t = seconds();
    if (auto r = instrument.step(t)) send(*r);
    while (!instrument.busy() && !queue.empty()) {
      const std::string line = queue.front();
      queue.pop_front();
      if (log) std::fprintf(stderr, "station-emu: t=%.3f <- %s\n", t, line.c_str());
      if (auto r = instrument.on_line(line, t)) send(*r);
    }
    {
      std::lock_guard<std::mutex> lk(mu);
      pointing = {instrument.time(), instrument.hz(), instrument.v()};
    }
    if (tx_line.enabled())
      for (size_t n; (n = tx_line.pop(now_ns(), buf, sizeof buf)) > 0;) serial.write_all(buf, n);
    // Sleep until input or ~0.5 ms (the axes' step), shorter while paced bytes are due.
    serial.wait_readable(500);
  }
  return 0;
}
