// "HOST:PORT" of an MQTT broker (`mqtt.broker`, `--mqtt`): a name or IPv4 address, or an IPv6
// address in brackets ("[::1]:1883").
#pragma once

#include <string>

namespace sg::plant {

struct BrokerAddress {
  std::string host;
  int port = 1883;
  std::string to_string() const;  // back to HOST:PORT
};

// Throws std::invalid_argument with one line naming the text ("broker 'x': expected HOST:PORT").
BrokerAddress parse_broker_address(const std::string& text);

// A cell name as it goes into a topic: non-empty, no '/', '+', '#' (std::invalid_argument).
void check_cell_name(const std::string& cell);

}  // namespace sg::plant
