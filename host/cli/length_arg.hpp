// Length options of a subcommand in metres. A length takes its unit ("90mm", "9cm", "0.09m",
// parsed by sg::calib::parse_length) except where the command says a bare number is metres
// (metres_arg). A bad value is a sg::cli::Failure (status 2) naming the flag.
#pragma once

#include <stdexcept>
#include <string>

#include "calib/board.hpp"
#include "command.hpp"
#include "number_arg.hpp"

namespace sg::cli {

// allow_zero: also accept a zero length ("0", "0mm", "0m"), e.g. a flat part's thickness.
inline double length_arg(const std::string& text, const char* flag, bool allow_zero = false) {
  if (allow_zero && (text == "0" || text == "0m" || text == "0mm" || text == "0cm")) return 0.0;
  try {
    return calib::parse_length(text);
  } catch (const std::invalid_argument& e) {
    throw Failure(std::string("--") + flag + ": " + e.what(), 2);
  }
}

// A length where metres are the only reading of a bare number (the arm's Cartesian options, in
// line with the pose given in metres): "0.05" is 5 cm, "5cm" and "50mm" too; >= 0.
inline double metres_arg(const std::string& text, const char* flag) {
  if (const auto v = whole_number(text)) {
    if (!(*v >= 0))
      throw Failure(std::string("--") + flag + ": '" + text + "' must be a length >= 0", 2);
    return *v;
  }
  return length_arg(text, flag, true);
}

}  // namespace sg::cli
