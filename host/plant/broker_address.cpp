#include "plant/broker_address.hpp"

#include <stdexcept>

namespace sg::plant {

std::string BrokerAddress::to_string() const {
  const bool v6 = host.find(':') != std::string::npos;
  return (v6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

BrokerAddress parse_broker_address(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("broker '" + text + "': " + why);
  };
  const size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw bad("expected HOST:PORT");
  BrokerAddress a;
  a.host = text.substr(0, colon);
  if (a.host.front() == '[') {
    if (a.host.size() < 3 || a.host.back() != ']') throw bad("an IPv6 address needs [ADDR]");
    a.host = a.host.substr(1, a.host.size() - 2);
  } else if (a.host.find(':') != std::string::npos) {
    throw bad("an IPv6 address goes in brackets: [ADDR]:PORT");
  }
  const std::string port = text.substr(colon + 1);
  if (port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5)
    throw bad("port '" + port + "' is not a number");
  a.port = std::stoi(port);
  if (a.port < 1 || a.port > 65535) throw bad("port must be in 1..65535");
  return a;
}

void check_cell_name(const std::string& cell) {
  if (cell.empty() || cell.find_first_of("/+#") != std::string::npos)
    throw std::invalid_argument("cell name must be non-empty without '/', '+' or '#', got '" +
                                cell + "'");
}

}  // namespace sg::plant
