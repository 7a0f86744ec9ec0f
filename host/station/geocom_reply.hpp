// GeoCOM ASCII replies.
//
//   %R1P,<RC_COM>,<TrId>:<RC>[,<V0>[,<V1>...]]<CR><LF>
//
// RC_COM is the return code of the communication layer (0 = the request reached the
// procedure), TrId the transaction id of the request (0 when it had none), RC the procedure's
// return code (return_codes.hpp) and V0.. its values, formatted as in geocom_fields.hpp.
// parse_reply checks the frame only (prefix, integers, separators); the typed calls then parse
// each value with the expected type and count.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sg::station {

struct Reply {
  int com_rc = 0;
  int trid = 0;
  int rc = 0;
  std::vector<std::string> values;  // raw fields after the return code
};

// Parses one reply line (without its line end; a trailing CR is tolerated). On failure
// returns nullopt and, when why != nullptr, says what is wrong.
std::optional<Reply> parse_reply(std::string_view line, std::string* why = nullptr);

// The bytes the instrument sends, CR LF included (used by the emulator and tests).
std::string format_reply(const Reply& r);

// Typed value access: value i of the reply as the given type, or nullopt when it is missing
// or malformed.
std::optional<double> reply_double(const Reply& r, size_t i);
std::optional<int64_t> reply_integer(const Reply& r, size_t i);
std::optional<std::string> reply_string(const Reply& r, size_t i);

}  // namespace sg::station
