// Every LocateOptions value by name: the one list that `cell.yaml`'s `locate:` block and the
// `--option KEY=VALUE` of `stereograsp locate` read, with each value's range and unit. Keys are
// snake_case, SI (metres: suffix _m); `stereograsp locate --list-options` prints the keys with
// their defaults.
#pragma once

#include <string>
#include <vector>

#include "locate/locator.hpp"

namespace sg::locate {

struct LocateOptionInfo {
  const char* key;
  const char* unit;  // "m" (a length), "px", "deg", or "" (a plain number)
  bool integer;      // whole numbers only (flags: 0 or 1)
  double lo, hi;     // accepted range, inclusive
  const char* help;
  double (*get)(const LocateOptions&);
  void (*set)(LocateOptions&, double);
};

const std::vector<LocateOptionInfo>& locate_option_table();

// nullptr for an unknown key.
const LocateOptionInfo* find_locate_option(const std::string& key);

// Sets one option. Throws std::invalid_argument with one line naming the key: unknown key (the
// message lists none, see locate_option_table), not a whole number, outside the range.
void set_locate_option(LocateOptions& options, const std::string& key, double value);

// Checks that hold between options (z_min < z_max, an odd ECC blur); throws
// std::invalid_argument naming the keys.
void check_locate_options(const LocateOptions& options);

}  // namespace sg::locate
