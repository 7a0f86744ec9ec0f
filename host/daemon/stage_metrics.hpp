// Per-stage latency metrics: count, last, mean, max and a latency histogram of each named stage
// (milliseconds). The histogram's upper bounds are kBucketsMs (cumulative counts are the
// Prometheus convention; `counts` here are per bucket, the last one is "above the largest bound").
//
//   sg::daemon::StageMetrics m;
//   m.add("locate", 7.9);
//   nlohmann::json j = m.to_json();   // {"locate": {"n": 1, "last_ms": 7.9, "mean_ms": 7.9, ...}}
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <map>
#include <mutex>
#include <string>

namespace sg::daemon {

inline constexpr std::array<double, 12> kBucketsMs = {1,   2,   5,   10,   20,   50,
                                                      100, 200, 500, 1000, 2000, 5000};

struct StageStats {
  long n = 0;
  std::array<long, kBucketsMs.size() + 1> counts{};  // per bucket; counts.back(): > 5000 ms
  double last_ms = 0, sum_ms = 0, max_ms = 0;
  double mean_ms() const { return n ? sum_ms / static_cast<double>(n) : 0.0; }
};

class StageMetrics {
 public:
  void add(const std::string& stage, double ms);
  StageStats get(const std::string& stage) const;
  std::map<std::string, StageStats> snapshot() const;
  nlohmann::json to_json() const;

 private:
  mutable std::mutex mu_;
  std::map<std::string, StageStats> stats_;
};

}  // namespace sg::daemon
