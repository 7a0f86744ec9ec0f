#include "station/geocom_request.hpp"

#include "station/geocom_fields.hpp"

namespace sg::station {
namespace {
std::optional<Request> fail(std::string* why, const char* what) {
  if (why) *why = what;
  return std::nullopt;
}
}  // namespace

std::string format_request(const Request& r) {
  std::string s = "\n%R1Q,";
  s.append(std::to_string(r.rpc));
  if (r.trid) s.append(",").append(std::to_string(*r.trid));
  s.push_back(':');
  for (size_t i = 0; i < r.params.size(); ++i) {
    if (i) s.push_back(',');
    s.append(r.params[i]);
  }
  s += "\r\n";
  return s;
}

std::optional<Request> parse_request(std::string_view line, std::string* why) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  for (char c : line)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return fail(why, "control character");
  constexpr std::string_view kPrefix = "%R1Q,";
  if (line.substr(0, kPrefix.size()) != kPrefix) return fail(why, "does not start with %R1Q,");
  line.remove_prefix(kPrefix.size());
  const size_t colon = line.find(':');
  if (colon == std::string_view::npos) return fail(why, "no ':' after the RPC number");
  const std::vector<std::string_view> head = split_fields(line.substr(0, colon));
  if (head.empty() || head.size() > 2) return fail(why, "expected <RPC>[,<TrId>] before ':'");
  Request r;
  const auto rpc = parse_integer_field(head[0]);
  if (!rpc || *rpc < 0 || *rpc > 65535) return fail(why, "RPC number is not an integer 0..65535");
  r.rpc = int(*rpc);
  if (head.size() == 2) {
    const auto id = parse_integer_field(head[1]);
    if (!id || *id < 0 || *id > 65535) return fail(why, "TrId is not an integer 0..65535");
    r.trid = int(*id);
  }
  for (std::string_view p : split_fields(line.substr(colon + 1))) {
    if (p.empty()) return fail(why, "empty parameter");
    r.params.emplace_back(p);
  }
  return r;
}

}  // namespace sg::station
