// One libmosquitto client configured from the `mqtt:` block: broker address, user name and
// password (first line of password_file), TLS (ca, optionally cert + key).
//
//   sg::plant::ClientSettings s = sg::plant::client_settings(cfg.mqtt);   // throws on bad config
//   sg::plant::MosqPtr m = sg::plant::new_client(s, "stereograsp-cell1-42", this);
#pragma once

#include <memory>
#include <string>

#include "daemon/cell_config.hpp"
#include "plant/broker_address.hpp"

struct mosquitto;

namespace sg::plant {

struct ClientSettings {
  BrokerAddress broker;
  std::string username, password;  // password: read from the password file
  std::string ca, cert, key;       // TLS when ca is set; cert + key: client certificate
  int keepalive_s = 10;            // the broker declares the client dead after 1.5 x this
};

// Throws std::invalid_argument naming the key: a bad broker address, an unreadable or empty
// password file, a password file without a user name, cert without key (or the reverse), a
// client certificate without a CA.
ClientSettings client_settings(const daemon::MqttConfig& cfg);

struct MosqDeleter {
  void operator()(mosquitto* m) const;
};
using MosqPtr = std::unique_ptr<mosquitto, MosqDeleter>;

// A new client with clean session, the credentials and TLS set (mosquitto_username_pw_set,
// mosquitto_tls_set). Throws std::runtime_error with libmosquitto's reason when it refuses them
// (e.g. an unreadable CA file).
MosqPtr new_client(const ClientSettings& s, const std::string& client_id, void* userdata);

std::string mosq_error(int rc);  // mosquitto_strerror, with the errno text for MOSQ_ERR_ERRNO

}  // namespace sg::plant
