// Where the web view listens and who may use it: "ADDR:PORT" parsing, the loopback rule, the
// bearer token file.
//
//   sg::web::ListenAddress a = sg::web::parse_listen("127.0.0.1:0");   // port 0: any free one
//   a.loopback();            // true: read-only pages are open without the token
//   std::string tok = sg::web::read_token_file("/etc/stereograsp/web.token");
#pragma once

#include <stdexcept>
#include <string>

namespace sg::web {

// A configuration mistake (bad address, non-loopback bind without a token, bad token file):
// `stereograsp run` exits with status 2 on it.
struct WebConfigError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

struct ListenAddress {
  std::string host;  // "127.0.0.1", "0.0.0.0", "::1", "localhost", ... (no brackets)
  int port = 0;      // 0: a free port is picked when binding
  bool loopback() const;
  std::string url(int bound_port) const;  // "http://127.0.0.1:8080/", "http://[::1]:8080/"
};

// "HOST:PORT" or "[V6]:PORT"; "PORT" and ":PORT" are 127.0.0.1:PORT (loopback by default).
// Throws WebConfigError naming the text on anything else.
ListenAddress parse_listen(const std::string& text);

// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback_host(const std::string& host);

// The token: the first line of the file, surrounding blanks removed. Throws WebConfigError when
// the file cannot be read or the token is shorter than 8 characters.
std::string read_token_file(const std::string& path);

}  // namespace sg::web
