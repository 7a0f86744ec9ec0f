#include "daemon/json_log.hpp"

#include <cmath>
#include <iostream>
#include <stdexcept>

namespace sg::daemon {

JsonLog::JsonLog(const std::string& path) : t0_(std::chrono::steady_clock::now()) {
  if (path.empty()) return;
  file_.open(path, std::ios::app);
  if (!file_) throw std::runtime_error(path + ": cannot open the log file for writing");
  to_stderr_ = false;
}

double JsonLog::seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

void JsonLog::write(const std::string& level, const std::string& event, nlohmann::json fields) {
  nlohmann::json j = {
      {"t", std::round(seconds() * 1000.0) / 1000.0}, {"level", level}, {"event", event}};
  if (fields.is_object())
    for (auto it = fields.begin(); it != fields.end(); ++it) j[it.key()] = it.value();
  const std::string line = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::vector<std::function<void(const nlohmann::json&)>> sinks;
  {
    std::lock_guard<std::mutex> lk(mu_);
    if (to_stderr_) {
      std::cerr << line << "\n" << std::flush;
    } else {
      file_ << line << "\n" << std::flush;
    }
    sinks = sinks_;
  }
  for (const auto& s : sinks) s(j);
}

void JsonLog::add_sink(std::function<void(const nlohmann::json&)> sink) {
  std::lock_guard<std::mutex> lk(mu_);
  sinks_.push_back(std::move(sink));
}

void JsonLog::info(const std::string& e, nlohmann::json f) {
  write("info", e, std::move(f));
}
void JsonLog::warn(const std::string& e, nlohmann::json f) {
  write("warn", e, std::move(f));
}
void JsonLog::error(const std::string& e, nlohmann::json f) {
  write("error", e, std::move(f));
}

}  // namespace sg::daemon
