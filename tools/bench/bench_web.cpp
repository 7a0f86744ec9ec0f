// What open viewers cost the cell: `stereograsp run` on tools/cell-sim (sim camera, armfw-emu,
// the cell stopped so it processes frames without grasping) with the web view on, its pipeline
// rate (pairs processed per second, from /api/status) measured in alternating windows with no
// viewer and with `viewers` viewers, each one an open /stream.mjpg and an open /events
// connection read as fast as loopback allows (by this program, not the daemon). The peer (no
// viewer) is measured in the same run, interleaved. Besides the rate, which other load on the
// machine moves, the daemon's CPU time (/proc/PID/stat) per processed pair is reported for both.
//
//   build/host/bin/bench_web            (SG_BENCH_WINDOW_S=8 and SG_BENCH_ROUNDS=3 by default)
#include <benchmark/benchmark.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <time.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "web/web_server.hpp"

namespace {

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
}

double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
}

// One viewer connection: sends a GET, then reads and discards until stopped.
class Viewer {
 public:
  double cpu() const { return double(cpu_ns_.load()) * 1e-9; }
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
            cpu_ns_ = static_cast<uint64_t>(thread_cpu_s() * 1e9);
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

// CPU seconds (user + system) of a process and its finished children.
double cpu_of(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(in)), {});
  std::istringstream f(s.substr(s.rfind(')') + 2));
  std::string x;
  double utime = 0, stime = 0;
  for (int field = 3; field <= 15 && f >> x; ++field) {
    if (field == 14) utime = std::atof(x.c_str());
    if (field == 15) stime = std::atof(x.c_str());
  }
  return (utime + stime) / double(sysconf(_SC_CLK_TCK));
}

uint64_t frames_of(httplib::Client& c) {
  auto r = c.Get("/api/status");
  if (!r || r->status != 200) return 0;
  return nlohmann::json::parse(r->body).value("frames", uint64_t{0});
}

void BM_Viewers(benchmark::State& st) {
  const int viewers = static_cast<int>(st.range(0));
  const double window_s = env_or("SG_BENCH_WINDOW_S", 8);
  const int rounds = static_cast<int>(env_or("SG_BENCH_ROUNDS", 3));
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("bench-web-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  // The shipped sim cell, waiting stopped, status every 0.25 s.
  const std::string src = std::string(SG_SOURCE_DIR) + "/tools/cell-sim/";
  std::ifstream shipped(src + "cell.yaml");
  std::string yaml((std::istreambuf_iterator<char>(shipped)), {});
  for (const char* f : {"stereo_calibration.yaml", "handeye.yaml", "workpiece.yaml.gz"}) {
    const std::string q = std::string("\"") + f + "\"";
    yaml.replace(yaml.find(q), q.size(), "\"" + src + f + "\"");
  }
  const std::string arm = "\"../../firmware/arms/desktop6.yaml\"";
  yaml.replace(yaml.find(arm), arm.size(), "\"" + src + "../../firmware/arms/desktop6.yaml\"");
  yaml.replace(yaml.find("  cycles: 0"), 10, "  cycles: 0\n  autostart: 0");
  yaml.replace(yaml.find("  status_period_s: 1.0"), 22, "  status_period_s: 0.25");
  std::ofstream((dir / "cell.yaml").string()) << yaml;

  sg::test::ChildProcess daemon({std::string(SG_BIN_DIR) + "/stereograsp", "run", "--config",
                                 (dir / "cell.yaml").string(), "--emulator", "--web", "127.0.0.1:0",
                                 "--log", (dir / "log.jsonl").string()});
  const std::string line = daemon.read_line(std::chrono::seconds(30));
  if (line.rfind("web: ", 0) != 0) {
    st.SkipWithError(("no web: line from stereograsp run, got '" + line + "'").c_str());
    return;
  }
  const int port = std::stoi(line.substr(line.rfind(':') + 1));
  httplib::Client c("127.0.0.1", port);
  std::this_thread::sleep_for(std::chrono::seconds(3));  // camera and link up, first frames

  std::vector<double> rate0, rateN, cpu0, cpuN;  // pairs/s; daemon CPU ms per pair
  std::atomic<uint64_t> bytes{0};
  double bytes_per_s = 0;
  for (auto _ : st) {
    for (int r = 0; r < rounds; ++r) {
      for (int phase = 0; phase < 2; ++phase) {
        std::vector<std::unique_ptr<Viewer>> v;
        if (phase == 1)
          for (int i = 0; i < viewers; ++i) {
            v.push_back(std::make_unique<Viewer>(port, "/stream.mjpg", bytes));
            v.push_back(std::make_unique<Viewer>(port, "/events", bytes));
          }
        std::this_thread::sleep_for(std::chrono::seconds(1));  // settle
        const uint64_t f0 = frames_of(c), b0 = bytes;
        const double c0 = cpu_of(daemon.pid());
        const auto t0 = std::chrono::steady_clock::now();
        std::this_thread::sleep_for(std::chrono::duration<double>(window_s));
        const uint64_t f1 = frames_of(c);
        const double c1 = cpu_of(daemon.pid());
        const double dt =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double frames = f1 > f0 ? double(f1 - f0) : 0;
        (phase == 0 ? rate0 : rateN).push_back(frames / dt);
        (phase == 0 ? cpu0 : cpuN).push_back(frames > 0 ? 1e3 * (c1 - c0) / frames : 0);
        if (phase == 1) bytes_per_s = double(bytes - b0) / dt;
      }
    }
  }
  daemon.signal(SIGINT);
  daemon.wait(std::chrono::seconds(15));
  std::filesystem::remove_all(dir);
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

void BM_WebViewCpu(benchmark::State& st) {
  const int viewers = static_cast<int>(st.range(0));
  const double seconds = env_or("SG_BENCH_WINDOW_S", 8);
  sg::web::WebOptions o;
  o.listen = "127.0.0.1:0";
  o.K1 = (cv::Mat_<double>(3, 3) << 620, 0, 320, 0, 620, 240, 0, 0, 1);
  o.D1 = cv::Mat::zeros(1, 5, CV_64F);
  auto web = std::make_shared<sg::web::WebServer>(o);
  web->start(nullptr);
  // A textured frame (JPEG size like the sim cell's) and a detection in it.
  cv::Mat left(480, 640, CV_8UC3);
  cv::randu(left, 0, 255);
  cv::GaussianBlur(left, left, {0, 0}, 2.0);
  sg::locate::LocateResult r;
  r.found = true;
  sg::locate::Instance in;
  in.T_cam_obj = cv::Affine3d(cv::Vec3d(0.3, 0.2, 0.1), cv::Vec3d(0.02, 0.01, 0.6));
  in.outline_px = {{250, 180}, {390, 190}, {380, 300}, {245, 290}};
  in.centre_px = {316, 240};
  in.inliers = 35;
  r.instances = {in};
  sg::daemon::StageMetrics m;
  for (const char* k :
       {"locate", "locate.rectify", "locate.features", "locate.match", "locate.homography",
        "locate.stereo", "locate.centre", "locate.pose", "locate.align"})
    m.add(k, 5);
  armlink_Telemetry t = armlink_Telemetry_init_zero;
  t.q_count = 6;
  std::atomic<uint64_t> bytes{0};
  std::vector<std::unique_ptr<Viewer>> v;
  for (int i = 0; i < viewers; ++i) {
    v.push_back(std::make_unique<Viewer>(web->port(), "/stream.mjpg", bytes));
    v.push_back(std::make_unique<Viewer>(web->port(), "/events", bytes));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  double cpu = 0, wall = 0;
  uint64_t b = 0;
  for (auto _ : st) {
    const auto viewers_cpu = [&] {
      double c = 0;
      for (const auto& x : v) c += x->cpu();
      return c;
    };
    const double c0 = process_cpu_s() - viewers_cpu();
    const uint64_t b0 = bytes;
    const auto t0 = std::chrono::steady_clock::now();
    auto next = t0;
    for (uint64_t i = 0;
         std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(seconds); ++i) {
      const double ts = double(i) / 50;
      for (int k = 0; k < 6; ++k) t.q[k] = float(0.5 * std::sin(ts + k));
      web->on_telemetry(t);
      if (i % 2 == 0) {
        const sg::daemon::FrameEvent f{ts, i / 2, left, &r};
        web->on_frame(f);
        web->on_pose(sg::daemon::PoseEvent{ts, i / 2, in});
      }
      if (i % 12 == 0) {
        sg::daemon::CellStatus s;
        s.state = "search";
        s.frames = i / 2;
        s.stages = m.snapshot();
        web->on_status(s);
      }
      next += std::chrono::milliseconds(20);
      std::this_thread::sleep_until(next);
    }
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cpu = process_cpu_s() - viewers_cpu() - c0;
    b = bytes - b0;
  }
  v.clear();
  web->stop();
  st.counters["web_cpu_ms_per_s"] = 1e3 * cpu / wall;
  st.counters["viewer_MB_per_s"] = double(b) / wall / 1e6;
}

BENCHMARK(BM_WebViewCpu)->Arg(0)->Arg(1)->Arg(20)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
