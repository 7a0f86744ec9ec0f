// The capture side of the daemon: a thread that opens the camera, pushes every pair into a
// DropOldestQueue, reports a camera that stops delivering (no frame for `timeout`), and reopens
// a stalled or failed camera with backoff. Failing to open the camera the first time is fatal.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "camera/stereo_source.hpp"
#include "daemon/frame_queue.hpp"
#include "daemon/json_log.hpp"

namespace sg::daemon {

class CaptureThread {
 public:
  using Opener = std::function<std::unique_ptr<camera::StereoSource>()>;
  CaptureThread(Opener open, DropOldestQueue<camera::StereoFrame>& queue, double timeout_s,
                JsonLog& log);
  ~CaptureThread();  // stops and joins

  void start();
  void stop();
  bool fatal() const { return fatal_; }
  std::string fatal_error() const;
  bool delivering() const { return !stalled_ && source_open_; }
  uint64_t captured() const { return captured_; }
  int stalls() const { return stalls_; }
  int reopens() const { return reopens_; }

 private:
  void loop();
  Opener open_;
  DropOldestQueue<camera::StereoFrame>& queue_;
  double timeout_s_;
  JsonLog& log_;
  std::thread thread_;
  std::atomic<bool> stop_{false}, fatal_{false}, stalled_{false}, source_open_{false};
  std::atomic<uint64_t> captured_{0};
  std::atomic<int> stalls_{0}, reopens_{0};
  mutable std::mutex mu_;
  std::string fatal_error_;
};

}  // namespace sg::daemon
