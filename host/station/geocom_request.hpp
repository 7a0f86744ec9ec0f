// GeoCOM ASCII requests.
//
//   <LF>%R1Q,<RPC>[,<TrId>]:[<P0>[,<P1>...]]<CR><LF>
//
// The leading LF makes the instrument discard whatever partial input it holds; the request
// ends with CR LF. RPC is the procedure number (e.g. 2107 = TMC_GetAngle5), TrId the
// transaction id the instrument copies into its reply, P0.. the parameters formatted as in
// geocom_fields.hpp. A request without parameters still has the ':' ("%R1Q,0,1:").
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sg::station {

struct Request {
  int rpc = 0;
  std::optional<int> trid;          // absent in "%R1Q,5004:"
  std::vector<std::string> params;  // already formatted fields
};

// The bytes to send, leading LF and trailing CR LF included.
std::string format_request(const Request& r);

// Parses one request line (without its line end; a trailing CR is tolerated). The inverse of
// format_request, used by the emulator and the fuzz tests. On failure returns nullopt and, when
// why != nullptr, says what is wrong.
std::optional<Request> parse_request(std::string_view line, std::string* why = nullptr);

}  // namespace sg::station
