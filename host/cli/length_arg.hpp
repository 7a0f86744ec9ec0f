// A length option of a subcommand ("90mm", "9cm", "0.09m") in metres, parsed by
// sg::calib::parse_length; a bad value is a sg::cli::Failure (status 2) naming the flag.
#pragma once

#include <stdexcept>
#include <string>

#include "calib/board.hpp"
#include "command.hpp"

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

}  // namespace sg::cli
