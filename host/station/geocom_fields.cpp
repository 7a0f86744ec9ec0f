#include "station/geocom_fields.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace sg::station {
namespace {
bool is_digit(char c) {
  return c >= '0' && c <= '9';
}
}  // namespace

std::optional<int64_t> parse_integer_field(std::string_view f) {
  if (f.empty() || f.size() > 20) return std::nullopt;
  size_t i = f[0] == '-' ? 1 : 0;
  if (i == f.size()) return std::nullopt;
  for (size_t k = i; k < f.size(); ++k)
    if (!is_digit(f[k])) return std::nullopt;
  int64_t v = 0;
  const auto r = std::from_chars(f.data(), f.data() + f.size(), v);
  if (r.ec != std::errc() || r.ptr != f.data() + f.size()) return std::nullopt;
  return v;
}

std::optional<double> parse_double_field(std::string_view f) {
  if (f.empty() || f.size() > 40) return std::nullopt;
  // Grammar check first: from_chars alone would accept "inf", "nan" and hex floats.
  size_t i = 0;
  if (f[i] == '-') ++i;
  const size_t int_start = i;
  while (i < f.size() && is_digit(f[i])) ++i;
  if (i == int_start) return std::nullopt;  // at least one digit before any '.'
  if (i < f.size() && f[i] == '.') {
    ++i;
    const size_t frac_start = i;
    while (i < f.size() && is_digit(f[i])) ++i;
    if (i == frac_start) return std::nullopt;
  }
  if (i < f.size() && (f[i] == 'e' || f[i] == 'E')) {
    ++i;
    if (i < f.size() && (f[i] == '-' || f[i] == '+')) ++i;
    const size_t exp_start = i;
    while (i < f.size() && is_digit(f[i])) ++i;
    if (i == exp_start) return std::nullopt;
  }
  if (i != f.size()) return std::nullopt;
  double v = 0;
  const auto r = std::from_chars(f.data(), f.data() + f.size(), v);
  if (r.ec != std::errc() || r.ptr != f.data() + f.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<std::string> parse_string_field(std::string_view f) {
  if (f.size() < 2 || f.front() != '"' || f.back() != '"') return std::nullopt;
  const std::string_view in = f.substr(1, f.size() - 2);
  for (char c : in)
    if (c == '"' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return std::nullopt;
  return std::string(in);
}

std::string format_integer_field(int64_t v) {
  return std::to_string(v);
}

std::string format_double_field(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10f", v);
  return buf;
}

std::string format_string_field(const std::string& s) {
  return "\"" + s + "\"";
}

std::vector<std::string_view> split_fields(std::string_view text) {
  std::vector<std::string_view> out;
  if (text.empty()) return out;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(text.substr(start));
      return out;
    }
    out.push_back(text.substr(start, comma - start));
    start = comma + 1;
  }
}

}  // namespace sg::station
