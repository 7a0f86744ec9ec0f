// Angle and angular-speed arguments in radians: a bare number is radians, or the unit is spelled
// ("30deg", "100gon", "1.2rad"; speeds "5deg/s", "10gon/s", "0.1rad/s"). A bad value is a
// sg::cli::Failure (status 2) naming `what`.
#pragma once

#include <numbers>
#include <string>

#include "command.hpp"
#include "number_arg.hpp"

namespace sg::cli {

// allow_gon: also accept gon (400 to the turn), the surveyor's unit of the total station.
inline double angle_arg(const std::string& text, const std::string& what, bool per_second = false,
                        bool allow_gon = true) {
  const std::string suffix = per_second ? "/s" : "";
  const std::string units = per_second ? (allow_gon ? "rad/s, deg/s or gon/s" : "rad/s or deg/s")
                                       : (allow_gon ? "rad, deg or gon" : "rad or deg");
  struct Unit {
    const char* name;
    double to_rad;
  };
  const Unit table[] = {
      {"rad", 1.0}, {"deg", std::numbers::pi / 180.0}, {"gon", std::numbers::pi / 200.0}};
  std::string number = text;
  double scale = 1.0;
  for (const Unit& u : table) {
    const std::string name = u.name + suffix;
    if (text.size() > name.size() &&
        text.compare(text.size() - name.size(), name.size(), name) == 0) {
      if (!allow_gon && name.rfind("gon", 0) == 0) break;
      number = text.substr(0, text.size() - name.size());
      while (!number.empty() && number.back() == ' ') number.pop_back();
      scale = u.to_rad;
      break;
    }
  }
  const auto v = whole_number(number);
  if (v) return *v * scale;
  size_t used = 0;
  try {
    (void)std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used > 0) {  // a number, then something that is not a unit we know
    std::string unit = text.substr(used);
    while (!unit.empty() && unit.front() == ' ') unit.erase(0, 1);
    throw Failure(what + ": unknown unit '" + unit + "' (use " + units + ")", 2);
  }
  throw Failure(what + ": '" + text + "' is not a number (" + (per_second ? "rad/s" : "radians") +
                    ", or with a unit: " + units + ")",
                2);
}

}  // namespace sg::cli
