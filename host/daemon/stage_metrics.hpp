// Per-stage latency metrics: count, last, mean and max of each named stage (milliseconds).
//
//   sg::daemon::StageMetrics m;
//   m.add("locate", 7.9);
//   nlohmann::json j = m.to_json();   // {"locate": {"n": 1, "last_ms": 7.9, "mean_ms": 7.9, ...}}
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <mutex>
#include <string>

namespace sg::daemon {

struct StageStats {
  long n = 0;
  double last_ms = 0, sum_ms = 0, max_ms = 0;
  double mean_ms() const { return n ? sum_ms / static_cast<double>(n) : 0.0; }
};

class StageMetrics {
 public:
  void add(const std::string& stage, double ms);
  StageStats get(const std::string& stage) const;
  nlohmann::json to_json() const;

 private:
  mutable std::mutex mu_;
  std::map<std::string, StageStats> stats_;
};

}  // namespace sg::daemon
