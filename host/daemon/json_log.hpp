// Structured log: one JSON object per line, {"t": seconds since start, "level", "event", ...}.
//
//   sg::daemon::JsonLog log("/var/log/cell.jsonl");     // "" = stderr
//   log.info("state", {{"from", "search"}, {"to", "locate"}});
//   log.error("camera_stalled", {{"camera", "sim seed=3"}, {"silent_s", 2.0}});
// Thread-safe; each line is flushed as it is written.
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <mutex>
#include <string>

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

 private:
  std::mutex mu_;
  std::ofstream file_;
  bool to_stderr_ = true;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace sg::daemon
