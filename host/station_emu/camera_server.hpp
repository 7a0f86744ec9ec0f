// The overview camera's channel (station/camera_frame.hpp): a Unix-domain socket served by a
// thread of its own. Per request it takes the instrument's pointing at that moment (from the
// main loop, through `pointing`), renders it and sends the frame. One client at a time.
// Exposures follow each other at most at the camera's rate (CameraSpec::fps, the TS16's 30
// images/s): a request that comes sooner waits for its exposure.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <random>
#include <string>
#include <thread>

#include "overview_camera.hpp"

namespace sg::station_emu {

struct Pointing {
  double t = 0, hz = 0, v = 0;  // true state
};

class CameraServer {
 public:
  // Binds and listens at `path` (an old socket file there is replaced). Throws
  // std::runtime_error naming the path on failure. Serving starts at once.
  CameraServer(const std::string& path, const OverviewCamera& camera, const EdmSpec& noise,
               std::function<Pointing()> pointing, uint64_t seed);
  ~CameraServer();
  CameraServer(const CameraServer&) = delete;
  CameraServer& operator=(const CameraServer&) = delete;

 private:
  void run();
  void serve(int fd);
  std::string path_;
  const OverviewCamera& camera_;
  EdmSpec noise_;
  std::function<Pointing()> pointing_;
  std::mt19937_64 rng_;
  int listen_fd_ = -1;
  std::atomic<bool> stop_{false};
  uint64_t index_ = 0;
  std::chrono::steady_clock::time_point last_exposure_{};
  std::thread thread_;
};

}  // namespace sg::station_emu
