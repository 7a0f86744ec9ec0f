#include "station/geocom_reply.hpp"

#include "station/geocom_fields.hpp"

namespace sg::station {
namespace {
std::optional<Reply> fail(std::string* why, const char* what) {
  if (why) *why = what;
  return std::nullopt;
}
}  // namespace

std::optional<Reply> parse_reply(std::string_view line, std::string* why) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  for (char c : line)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return fail(why, "control character");
  constexpr std::string_view kPrefix = "%R1P,";
  if (line.substr(0, kPrefix.size()) != kPrefix) return fail(why, "does not start with %R1P,");
  line.remove_prefix(kPrefix.size());
  const size_t colon = line.find(':');
  if (colon == std::string_view::npos) return fail(why, "no ':' after the transaction id");
  const std::vector<std::string_view> head = split_fields(line.substr(0, colon));
  if (head.size() != 2) return fail(why, "expected <RC_COM>,<TrId> before ':'");
  Reply r;
  const auto com = parse_integer_field(head[0]);
  if (!com || *com < 0 || *com > 65535) return fail(why, "RC_COM is not an integer 0..65535");
  const auto id = parse_integer_field(head[1]);
  if (!id || *id < 0 || *id > 65535) return fail(why, "TrId is not an integer 0..65535");
  r.com_rc = int(*com);
  r.trid = int(*id);
  const std::vector<std::string_view> body = split_fields(line.substr(colon + 1));
  if (body.empty()) return fail(why, "no return code after ':'");
  const auto rc = parse_integer_field(body[0]);
  if (!rc || *rc < 0 || *rc > 65535) return fail(why, "return code is not an integer 0..65535");
  r.rc = int(*rc);
  for (size_t i = 1; i < body.size(); ++i) {
    if (body[i].empty()) return fail(why, "empty value");
    r.values.emplace_back(body[i]);
  }
  return r;
}

std::string format_reply(const Reply& r) {
  std::string s = "%R1P," + std::to_string(r.com_rc) + "," + std::to_string(r.trid) + ":" +
                  std::to_string(r.rc);
  for (const std::string& v : r.values) s += "," + v;
  s += "\r\n";
  return s;
}

std::optional<double> reply_double(const Reply& r, size_t i) {
  return i < r.values.size() ? parse_double_field(r.values[i]) : std::nullopt;
}
std::optional<int64_t> reply_integer(const Reply& r, size_t i) {
  return i < r.values.size() ? parse_integer_field(r.values[i]) : std::nullopt;
}
std::optional<std::string> reply_string(const Reply& r, size_t i) {
  return i < r.values.size() ? parse_string_field(r.values[i]) : std::nullopt;
}

}  // namespace sg::station
