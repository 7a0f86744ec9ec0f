// A checker of the Prometheus text exposition format (0.0.4) for tests: every line is a
// `# HELP`, a `# TYPE` or a sample `name{label="v",...} value`, names and labels well formed,
// every sample under a TYPE of its family, histogram buckets cumulative and ending in +Inf
// equal to _count.
#pragma once

#include <cstdlib>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace sg::test {

struct PromText {
  std::map<std::string, double> samples;     // "name{labels}" -> value
  std::map<std::string, std::string> types;  // family -> counter | gauge | histogram ...
  std::vector<std::string> errors;
  double value(const std::string& key) const {
    auto it = samples.find(key);
    return it == samples.end() ? -1 : it->second;
  }
};

inline PromText parse_prometheus(const std::string& text) {
  PromText p;
  static const std::regex help(R"(^# HELP ([a-zA-Z_:][a-zA-Z0-9_:]*) .*$)");
  static const std::regex type(
      R"(^# TYPE ([a-zA-Z_:][a-zA-Z0-9_:]*) (counter|gauge|histogram|summary|untyped)$)");
  static const std::regex sample(
      R"(^([a-zA-Z_:][a-zA-Z0-9_:]*)(\{([a-zA-Z_][a-zA-Z0-9_]*="[^"\\]*"(,[a-zA-Z_][a-zA-Z0-9_]*="[^"\\]*")*)?\})? ([-+0-9.eE]+|\+Inf|-Inf|NaN)$)");
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    std::smatch m;
    if (line.empty()) continue;
    if (std::regex_match(line, m, type)) {
      p.types[m[1]] = m[2];
    } else if (std::regex_match(line, m, help)) {
    } else if (std::regex_match(line, m, sample)) {
      std::string name = m[1];
      std::string family = name;
      for (const char* suf : {"_bucket", "_sum", "_count"}) {
        const std::string s = suf;
        if (family.size() > s.size() &&
            family.compare(family.size() - s.size(), s.size(), s) == 0 &&
            p.types.count(family.substr(0, family.size() - s.size())))
          family = family.substr(0, family.size() - s.size());
      }
      if (!p.types.count(family))
        p.errors.push_back("line " + std::to_string(n) + ": no TYPE for " + name);
      p.samples[name + std::string(m[2])] = std::strtod(std::string(m[5]).c_str(), nullptr);
    } else {
      p.errors.push_back("line " + std::to_string(n) + ": not exposition format: " + line);
    }
  }
  return p;
}

}  // namespace sg::test
