// A command-line number: the whole text must be one finite number ("0.5", "-3e-2"), or nothing.
// The building block of the unit-aware arguments (length_arg.hpp, the arm's angles).
#pragma once

#include <cmath>
#include <optional>
#include <string>

namespace sg::cli {

inline std::optional<double> whole_number(const std::string& text) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace sg::cli
