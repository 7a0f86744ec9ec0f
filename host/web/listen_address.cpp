#include "web/listen_address.hpp"

#include <arpa/inet.h>

#include <cctype>
#include <fstream>

namespace sg::web {

bool is_loopback_host(const std::string& host) {
  if (host == "localhost" || host == "::1") return true;
  in_addr a{};
  if (inet_pton(AF_INET, host.c_str(), &a) == 1) return (ntohl(a.s_addr) >> 24) == 127;
  return false;
}

bool ListenAddress::loopback() const {
  return is_loopback_host(host);
}

std::string ListenAddress::url(int bound_port) const {
  const bool v6 = host.find(':') != std::string::npos;
  return "http://" + (v6 ? "[" + host + "]" : host) + ":" + std::to_string(bound_port) + "/";
}

ListenAddress parse_listen(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return WebConfigError("web listen address '" + text + "': " + why +
                          " (expected ADDR:PORT, e.g. 127.0.0.1:8080 or [::1]:0)");
  };
  ListenAddress a;
  std::string port;
  const bool digits_only =
      !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
  if (digits_only || (text.size() > 1 && text[0] == ':')) {  // "8080", ":8080": loopback
    a.host = "127.0.0.1";
    port = digits_only ? text : text.substr(1);
  } else if (!text.empty() && text[0] == '[') {
    const size_t close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':')
      throw bad("unbalanced [ ]");
    a.host = text.substr(1, close - 1);
    port = text.substr(close + 2);
  } else {
    const size_t colon = text.rfind(':');
    if (colon == std::string::npos) throw bad("no port");
    a.host = text.substr(0, colon);
    port = text.substr(colon + 1);
    if (a.host.find(':') != std::string::npos) throw bad("an IPv6 address needs [ ]");
  }
  if (a.host.empty()) throw bad("no address");
  if (port.empty() || port.size() > 5) throw bad("bad port");
  for (char c : port)
    if (!std::isdigit(static_cast<unsigned char>(c))) throw bad("bad port");
  a.port = std::stoi(port);
  if (a.port > 65535) throw bad("port above 65535");
  return a;
}

std::string read_token_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw WebConfigError("web.token_file " + path + ": cannot be read");
  std::string line;
  std::getline(in, line);
  const auto blank = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  while (!line.empty() && blank(line.back())) line.pop_back();
  size_t i = 0;
  while (i < line.size() && blank(line[i])) ++i;
  line.erase(0, i);
  if (line.size() < 8)
    throw WebConfigError("web.token_file " + path +
                         ": the token (its first line) must have at least 8 characters");
  return line;
}

}  // namespace sg::web
