#include "plant/mqtt_session.hpp"

#include <mosquitto.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>
#include <stdexcept>

namespace sg::plant {
namespace {

void init_library() {
  static std::once_flag once;
  std::call_once(once, [] { mosquitto_lib_init(); });
}

}  // namespace

ClientSettings client_settings(const daemon::MqttConfig& cfg) {
  ClientSettings s;
  s.broker = parse_broker_address(cfg.broker);
  s.username = cfg.username;
  if (!cfg.password_file.empty()) {
    std::ifstream in(cfg.password_file);
    if (!in) throw std::invalid_argument("mqtt.password_file: cannot read " + cfg.password_file);
    std::getline(in, s.password);
    while (!s.password.empty() && (s.password.back() == '\r' || s.password.back() == '\n'))
      s.password.pop_back();
    if (s.password.empty())
      throw std::invalid_argument("mqtt.password_file: " + cfg.password_file +
                                  ": the first line (the password) is empty");
    if (s.username.empty())
      throw std::invalid_argument("mqtt.password_file is set but mqtt.username is empty");
  }
  s.ca = cfg.tls.ca;
  s.cert = cfg.tls.cert;
  s.key = cfg.tls.key;
  if (s.cert.empty() != s.key.empty())
    throw std::invalid_argument("mqtt.tls: cert and key go together (one of them is empty)");
  if (!s.cert.empty() && s.ca.empty())
    throw std::invalid_argument("mqtt.tls: a client certificate needs mqtt.tls.ca");
  return s;
}

void MosqDeleter::operator()(mosquitto* m) const {
  mosquitto_destroy(m);
}

std::string mosq_error(int rc) {
  if (rc == MOSQ_ERR_ERRNO) return std::strerror(errno);
  return mosquitto_strerror(rc);
}

MosqPtr new_client(const ClientSettings& s, const std::string& client_id, void* userdata) {
  init_library();
  MosqPtr m(mosquitto_new(client_id.c_str(), true, userdata));
  if (!m) throw std::runtime_error("mqtt: cannot create a client: " + mosq_error(MOSQ_ERR_ERRNO));
  mosquitto_int_option(m.get(), MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V311);
  if (!s.username.empty()) {
    const int rc = mosquitto_username_pw_set(m.get(), s.username.c_str(),
                                             s.password.empty() ? nullptr : s.password.c_str());
    if (rc != MOSQ_ERR_SUCCESS) throw std::runtime_error("mqtt.username: " + mosq_error(rc));
  }
  if (!s.ca.empty()) {
    const int rc =
        mosquitto_tls_set(m.get(), s.ca.c_str(), nullptr, s.cert.empty() ? nullptr : s.cert.c_str(),
                          s.key.empty() ? nullptr : s.key.c_str(), nullptr);
    if (rc != MOSQ_ERR_SUCCESS)
      throw std::runtime_error("mqtt.tls: libmosquitto refused ca=" + s.ca +
                               (s.cert.empty() ? "" : " cert=" + s.cert + " key=" + s.key) + ": " +
                               mosq_error(rc));
  }
  return m;
}

}  // namespace sg::plant
