// The named, disjoint seed sets of the locate accuracy benchmark. Every figure that steered a
// change (thresholds, options, the fallback) came from `tuning`; BENCHMARKS.md reports `report`
// only. Seeds 7000-9999 hold every seed used before the sets were named (7000-7069, 9000-9049).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace sg::tools {

struct SeedSet {
  const char* name;
  uint64_t first, last;  // inclusive
};

inline constexpr SeedSet kSeedSets[] = {{"tuning", 7000, 9999}, {"report", 50000, 59999}};

// Throws std::invalid_argument naming the set and the seeds when [first, first + count) leaves it.
inline SeedSet seed_set(const std::string& name, uint64_t first, uint64_t count) {
  for (const SeedSet& s : kSeedSets)
    if (name == s.name) {
      if (first < s.first || first + count - 1 > s.last)
        throw std::invalid_argument("--seed: seeds " + std::to_string(first) + ".." +
                                    std::to_string(first + count - 1) + " leave the " + name +
                                    " set (" + std::to_string(s.first) + ".." +
                                    std::to_string(s.last) + ")");
      return s;
    }
  throw std::invalid_argument("--set: unknown seed set '" + name + "' (tuning, report)");
}

inline uint64_t seed_set_first(const std::string& name) {
  for (const SeedSet& s : kSeedSets)
    if (name == s.name) return s.first;
  throw std::invalid_argument("--set: unknown seed set '" + name + "' (tuning, report)");
}

}  // namespace sg::tools
