// What open viewers cost the cell: the daemon of tools/cell-sim (sim camera, armfw-emu, the cell
// stopped so it processes frames without grasping) with the web view attached, its pipeline
// rate (pairs processed per second) measured in alternating windows with no viewer and with
// `viewers` viewers, each one an open /stream.mjpg and an open /events connection read as fast
// as loopback allows. The peer (no viewer) is measured in the same run, interleaved. Besides the
// rate (which other load on the machine moves), the cell's CPU time per processed pair (the
// process's CPU time less the viewer threads' own) is reported for both.
//
//   build/host/bin/bench_web --benchmark_filter=Viewers/20 --benchmark_min_time=1
//   (SG_BENCH_WINDOW_S=8 and SG_BENCH_ROUNDS=3 by default)
#include <benchmark/benchmark.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <time.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "daemon/cell_config.hpp"
#include "daemon/cell_daemon.hpp"
#include "daemon/cell_setup.hpp"
#include "daemon/emulator_process.hpp"
#include "web/web_server.hpp"

namespace {

struct FrameCounter : sg::daemon::CellObserver {
  std::atomic<uint64_t> frames{0};
  void on_frame(const sg::daemon::FrameEvent&) override { ++frames; }
};

double cpu_s(clockid_t c) {
  timespec t{};
  clock_gettime(c, &t);
  return double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
}

// One viewer connection: sends a GET, then reads and discards until stopped. Its own CPU time
// (cpu()) is left out of the cell's.
class Viewer {
 public:
  double cpu() const { return cpu_ns_.load() * 1e-9; }

  Viewer(int port, const std::string& path, std::atomic<uint64_t>& bytes)
      : thread_([this, port, path, &bytes] {
          fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
          timeval tv{0, 200000};
          setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
          sockaddr_in a{};
          a.sin_family = AF_INET;
          a.sin_port = htons(static_cast<uint16_t>(port));
          a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
          if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return;
          const std::string req = "GET " + path + " HTTP/1.1\r\nHost: bench\r\n\r\n";
          if (::send(fd_, req.data(), req.size(), 0) < 0) return;
          std::vector<char> buf(1 << 16);
          while (!stop_) {
            const ssize_t n = ::recv(fd_, buf.data(), buf.size(), 0);
            if (n > 0) bytes += static_cast<uint64_t>(n);
            cpu_ns_ = static_cast<uint64_t>(cpu_s(CLOCK_THREAD_CPUTIME_ID) * 1e9);
            if (n == 0) break;
          }
        }) {}
  ~Viewer() {
    stop_ = true;
    thread_.join();
    if (fd_ >= 0) ::close(fd_);
  }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> cpu_ns_{0};
  int fd_ = -1;
  std::thread thread_;
};

double env_or(const char* name, double def) {
  const char* e = std::getenv(name);
  return e && *e ? std::atof(e) : def;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

void BM_Viewers(benchmark::State& st) {
  const int viewers = static_cast<int>(st.range(0));
  const double window_s = env_or("SG_BENCH_WINDOW_S", 8);
  const int rounds = static_cast<int>(env_or("SG_BENCH_ROUNDS", 3));
  sg::daemon::EmulatorProcess emu(std::string(SG_BIN_DIR) + "/armfw-emu");
  sg::daemon::CellConfig cfg =
      sg::daemon::load_cell_config(std::string(SG_SOURCE_DIR) + "/tools/cell-sim/cell.yaml");
  cfg.cell.autostart = false;
  sg::daemon::CellDeps deps = sg::daemon::load_cell(cfg, emu.port());
  deps.status_line = false;
  auto counter = std::make_shared<FrameCounter>();
  sg::web::WebOptions wo;
  wo.listen = "127.0.0.1:0";
  wo.K1 = deps.K1;
  wo.D1 = deps.D1;
  wo.calibration_file = cfg.calibration;
  auto web = std::make_shared<sg::web::WebServer>(wo);
  deps.observers = {counter, web};
  const std::filesystem::path logf =
      std::filesystem::temp_directory_path() / ("bench-web-" + std::to_string(getpid()) + ".jsonl");
  sg::daemon::JsonLog log(logf.string());
  log.add_sink([web](const nlohmann::json& j) { web->on_log(j); });
  sg::daemon::CellDaemon daemon(cfg, std::move(deps), log);
  web->start([&daemon](const std::string& c) { return daemon.command(c); });
  std::atomic<bool> stop{false};
  std::thread run([&] { daemon.run(stop); });
  std::this_thread::sleep_for(std::chrono::seconds(3));  // camera and link up, first frames

  std::vector<double> rate0, rateN, cpu0, cpuN;  // pairs/s; cell CPU ms per pair
  std::atomic<uint64_t> bytes{0};
  double bytes_per_s = 0;
  for (auto _ : st) {
    for (int r = 0; r < rounds; ++r) {
      for (int phase = 0; phase < 2; ++phase) {
        std::vector<std::unique_ptr<Viewer>> v;
        if (phase == 1)
          for (int i = 0; i < viewers; ++i) {
            v.push_back(std::make_unique<Viewer>(web->port(), "/stream.mjpg", bytes));
            v.push_back(std::make_unique<Viewer>(web->port(), "/events", bytes));
          }
        std::this_thread::sleep_for(std::chrono::seconds(1));  // settle
        const auto viewers_cpu = [&] {
          double c = 0;
          for (const auto& x : v) c += x->cpu();
          return c;
        };
        const uint64_t f0 = counter->frames, b0 = bytes;
        const double c0 = cpu_s(CLOCK_PROCESS_CPUTIME_ID) - viewers_cpu();
        const auto t0 = std::chrono::steady_clock::now();
        std::this_thread::sleep_for(std::chrono::duration<double>(window_s));
        const double dt =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double c1 = cpu_s(CLOCK_PROCESS_CPUTIME_ID) - viewers_cpu();
        const uint64_t frames = counter->frames - f0;
        (phase == 0 ? rate0 : rateN).push_back(double(frames) / dt);
        (phase == 0 ? cpu0 : cpuN).push_back(frames ? 1e3 * (c1 - c0) / double(frames) : 0);
        if (phase == 1) bytes_per_s = double(bytes - b0) / dt;
      }
    }
  }
  stop = true;
  run.join();
  web->stop();
  std::filesystem::remove(logf);
  const double m0 = median(rate0), mN = median(rateN);
  st.counters["fps_no_viewer"] = m0;
  st.counters["fps_with_viewers"] = mN;
  st.counters["cost_pct"] = m0 > 0 ? 100.0 * (m0 - mN) / m0 : 0;
  st.counters["viewer_MB_per_s"] = bytes_per_s / 1e6;
  const double k0 = median(cpu0), kN = median(cpuN);
  st.counters["cpu_ms_per_pair_no_viewer"] = k0;
  st.counters["cpu_ms_per_pair_with_viewers"] = kN;
  st.counters["cpu_cost_pct"] = k0 > 0 ? 100.0 * (kN - k0) / k0 : 0;
  for (size_t i = 0; i < rate0.size(); ++i) {
    st.counters["round" + std::to_string(i) + "_fps_0"] = rate0[i];
    st.counters["round" + std::to_string(i) + "_fps_n"] = rateN[i];
  }
}

BENCHMARK(BM_Viewers)->Arg(20)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
