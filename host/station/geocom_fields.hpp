// The values of GeoCOM's ASCII protocol, one field at a time, parsed strictly: the whole field
// must be the value, nothing before or after it.
//
//   integer  [-]digits                          "0", "-12", "5004"   (no '+', no spaces)
//   double   [-]digits[.digits][(e|E)[-|+]digits] "1.5707963268", "-0.5", "3e-05"; finite only
//   string   "..." (double quotes, no quote inside) "\"TS16\""
//
// Formatting is the inverse: integers in decimal, doubles fixed-point with 10 decimals
// (1e-10 rad, 0.1 nm), strings quoted.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sg::station {

std::optional<int64_t> parse_integer_field(std::string_view field);
std::optional<double> parse_double_field(std::string_view field);
std::optional<std::string> parse_string_field(std::string_view field);

std::string format_integer_field(int64_t v);
std::string format_double_field(double v);
std::string format_string_field(const std::string& s);

// Splits "a,b,c" at commas (no quoting rules needed: GeoCOM strings hold no commas here).
// An empty text gives no fields; "a,,b" gives an empty middle field (rejected by the parsers).
std::vector<std::string_view> split_fields(std::string_view text);

}  // namespace sg::station
