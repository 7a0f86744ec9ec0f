#include "daemon/stage_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace sg::daemon {

void StageMetrics::add(const std::string& stage, double ms) {
  std::lock_guard<std::mutex> lk(mu_);
  StageStats& s = stats_[stage];
  ++s.n;
  s.last_ms = ms;
  s.sum_ms += ms;
  s.max_ms = std::max(s.max_ms, ms);
  size_t b = 0;
  while (b < kBucketsMs.size() && ms > kBucketsMs[b]) ++b;
  ++s.counts[b];
}

std::map<std::string, StageStats> StageMetrics::snapshot() const {
  std::lock_guard<std::mutex> lk(mu_);
  return stats_;
}

StageStats StageMetrics::get(const std::string& stage) const {
  std::lock_guard<std::mutex> lk(mu_);
  auto it = stats_.find(stage);
  return it == stats_.end() ? StageStats{} : it->second;
}

nlohmann::json StageMetrics::to_json() const {
  auto r3 = [](double v) { return std::round(v * 1000.0) / 1000.0; };
  std::lock_guard<std::mutex> lk(mu_);
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, s] : stats_)
    j[k] = {{"n", s.n},
            {"last_ms", r3(s.last_ms)},
            {"mean_ms", r3(s.mean_ms())},
            {"max_ms", r3(s.max_ms)}};
  return j;
}

}  // namespace sg::daemon
