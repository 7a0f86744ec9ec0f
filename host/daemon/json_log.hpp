// Structured log: one JSON object per line, {"t": seconds since start, "level", "event", ...}.
//
//   sg::daemon::JsonLog log("/var/log/cell.jsonl");     // "" = stderr
//   log.info("state", {{"from", "search"}, {"to", "locate"}});
//   log.error("camera_stalled", {{"camera", "sim seed=3"}, {"silent_s", 2.0}});
// Thread-safe; each line is flushed as it is written. Sinks (add_sink) see every line as JSON,
// after it is written, on the writer's thread; they must not block or write to this log.
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace sg::daemon {

class JsonLog {
 public:
  // Throws std::runtime_error naming the file when it cannot be opened for appending.
  explicit JsonLog(const std::string& path = "");

  void info(const std::string& event, nlohmann::json fields = nlohmann::json::object());
  void warn(const std::string& event, nlohmann::json fields = nlohmann::json::object());
  void error(const std::string& event, nlohmann::json fields = nlohmann::json::object());
  void write(const std::string& level, const std::string& event, nlohmann::json fields);

  double seconds() const;  // since construction
  void add_sink(std::function<void(const nlohmann::json&)> sink);

 private:
  std::mutex mu_;
  std::ofstream file_;
  bool to_stderr_ = true;
  std::chrono::steady_clock::time_point t0_;
  std::vector<std::function<void(const nlohmann::json&)>> sinks_;
};

}  // namespace sg::daemon
