// A CellObserver that keeps everything it is told, for tests: statuses, poses, events.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "daemon/cell_observer.hpp"

namespace sg::test {

class RecordingObserver : public sg::daemon::CellObserver {
 public:
  void on_status(const sg::daemon::CellStatus& s) override { add(statuses_, s.to_json()); }
  void on_pose(const sg::daemon::PoseEvent& p) override { add(poses_, p.to_json()); }
  void on_event(const nlohmann::json& e) override { add(events_, e); }

  std::vector<nlohmann::json> statuses() const { return copy(statuses_); }
  std::vector<nlohmann::json> poses() const { return copy(poses_); }
  std::vector<nlohmann::json> events() const { return copy(events_); }

  // Waits until `pred` holds over the recorded events / statuses, or `limit` passes.
  bool wait(const std::function<bool(const RecordingObserver&)>& pred,
            std::chrono::milliseconds limit) const {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until) {
      if (pred(*this)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return pred(*this);
  }
  bool has_event(const std::string& name) const {
    for (const auto& e : events())
      if (e.value("event", "") == name) return true;
    return false;
  }
  std::string last_state() const {
    const auto s = statuses();
    return s.empty() ? "" : s.back().value("state", "");
  }

 private:
  void add(std::vector<nlohmann::json>& v, nlohmann::json j) {
    std::lock_guard<std::mutex> lk(mu_);
    v.push_back(std::move(j));
  }
  std::vector<nlohmann::json> copy(const std::vector<nlohmann::json>& v) const {
    std::lock_guard<std::mutex> lk(mu_);
    return v;
  }
  mutable std::mutex mu_;
  std::vector<nlohmann::json> statuses_, poses_, events_;
};

}  // namespace sg::test
