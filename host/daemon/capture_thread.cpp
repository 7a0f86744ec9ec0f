#include "daemon/capture_thread.hpp"

#include <algorithm>

namespace sg::daemon {

using Clock = std::chrono::steady_clock;

CaptureThread::CaptureThread(Opener open, DropOldestQueue<camera::StereoFrame>& queue,
                             double timeout_s, JsonLog& log)
    : open_(std::move(open)), queue_(queue), timeout_s_(timeout_s), log_(log) {}

CaptureThread::~CaptureThread() {
  stop();
}

void CaptureThread::start() {
  thread_ = std::thread([this] { loop(); });
}

void CaptureThread::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

std::string CaptureThread::fatal_error() const {
  std::lock_guard<std::mutex> lk(mu_);
  return fatal_error_;
}

void CaptureThread::loop() {
  std::unique_ptr<camera::StereoSource> src;
  bool ever_opened = false;
  double backoff_s = 0.2;
  auto last_frame = Clock::now();
  auto pause = [&](double s) {
    const auto until = Clock::now() + std::chrono::milliseconds(static_cast<long>(s * 1000));
    while (!stop_ && Clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  };
  const auto poll =
      std::chrono::milliseconds(std::clamp(static_cast<long>(timeout_s_ * 250), 10L, 200L));
  while (!stop_) {
    if (!src) {
      try {
        src = open_();
        source_open_ = true;
        log_.info(ever_opened ? "camera_reopened" : "camera_open", {{"camera", src->describe()}});
        if (ever_opened) ++reopens_;
        ever_opened = true;
        backoff_s = 0.2;
        last_frame = Clock::now();
      } catch (const std::exception& e) {
        if (!ever_opened) {
          {
            std::lock_guard<std::mutex> lk(mu_);
            fatal_error_ = std::string("camera: ") + e.what();
          }
          log_.error("camera_missing", {{"error", e.what()}});
          fatal_ = true;
          queue_.close();
          return;
        }
        log_.error("camera_error", {{"error", e.what()}, {"retry_in_s", backoff_s}});
        pause(backoff_s);
        backoff_s = std::min(5.0, backoff_s * 2);
        continue;
      }
    }
    std::optional<camera::StereoFrame> f;
    try {
      f = src->next(poll);
    } catch (const std::exception& e) {
      log_.error("camera_failed", {{"camera", src->describe()}, {"error", e.what()}});
      src.reset();
      source_open_ = false;
      pause(backoff_s);
      continue;
    }
    if (f) {
      ++captured_;
      last_frame = Clock::now();
      if (stalled_) {
        stalled_ = false;
        log_.info("camera_resumed", {{"camera", src->describe()}});
      }
      if (queue_.push(std::move(*f)) && queue_.dropped() % 100 == 1)
        log_.warn("frames_dropped", {{"dropped", queue_.dropped()}});
      continue;
    }
    const double silent = std::chrono::duration<double>(Clock::now() - last_frame).count();
    if (silent >= timeout_s_) {
      ++stalls_;
      stalled_ = true;
      log_.error("camera_stalled",
                 {{"camera", src->describe()}, {"silent_s", silent}, {"action", "reopen"}});
      src.reset();
      source_open_ = false;
      pause(backoff_s);
      backoff_s = std::min(5.0, backoff_s * 2);
    }
  }
}

}  // namespace sg::daemon
