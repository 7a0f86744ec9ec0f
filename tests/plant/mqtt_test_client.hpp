// The subscriber (and command publisher) side of the plant tests, on libmosquitto with its own
// network thread (which reconnects by itself when the broker comes back).
//
//   sg::test::MqttTestClient sub(broker.port());            // clean session
//   sub.subscribe("stereograsp/c1/#", 1);
//   sub.wait([](const auto& msgs) { ... }, 10s);
#pragma once

#include <mosquitto.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace sg::test {

struct MqttMessage {
  std::string topic, payload;
  bool retained = false;
  nlohmann::json json() const { return nlohmann::json::parse(payload, nullptr, false); }
};

class MqttTestClient {
 public:
  // clean = false with a fixed id: a persistent session (the broker keeps QoS-1 messages for it
  // while it is away).
  explicit MqttTestClient(int port, const std::string& id = "", bool clean = true,
                          const std::string& user = "", const std::string& password = "") {
    mosquitto_lib_init();
    static int n = 0;
    const std::string cid =
        id.empty() ? "sg-test-" + std::to_string(::getpid()) + "-" + std::to_string(n++) : id;
    m_ = mosquitto_new(cid.c_str(), clean, this);
    if (!m_) throw std::runtime_error("mosquitto_new failed");
    mosquitto_connect_callback_set(m_, [](mosquitto* m, void* obj, int rc) {
      auto* self = static_cast<MqttTestClient*>(obj);
      std::lock_guard<std::mutex> lk(self->mu_);
      self->connected_ = rc == 0;
      for (const auto& [t, q] : self->subs_) mosquitto_subscribe(m, nullptr, t.c_str(), q);
    });
    mosquitto_subscribe_callback_set(m_, [](mosquitto*, void* obj, int, int, const int*) {
      auto* self = static_cast<MqttTestClient*>(obj);
      std::lock_guard<std::mutex> lk(self->mu_);
      ++self->subacks_;
    });
    mosquitto_publish_callback_set(m_, [](mosquitto*, void* obj, int mid) {
      auto* self = static_cast<MqttTestClient*>(obj);
      std::lock_guard<std::mutex> lk(self->mu_);
      self->acked_.push_back(mid);
    });
    mosquitto_message_callback_set(m_, [](mosquitto*, void* obj, const mosquitto_message* msg) {
      auto* self = static_cast<MqttTestClient*>(obj);
      std::lock_guard<std::mutex> lk(self->mu_);
      self->msgs_.push_back(
          {msg->topic, std::string(static_cast<const char*>(msg->payload), size_t(msg->payloadlen)),
           msg->retain});
    });
    mosquitto_reconnect_delay_set(m_, 1, 1, false);
    if (!user.empty()) mosquitto_username_pw_set(m_, user.c_str(), password.c_str());
    if (mosquitto_connect(m_, "127.0.0.1", port, 10) != MOSQ_ERR_SUCCESS)
      throw std::runtime_error("test client cannot connect to port " + std::to_string(port));
    mosquitto_loop_start(m_);
    if (!wait_until([&] { return connected(); }, std::chrono::seconds(5)))
      throw std::runtime_error("test client: no CONNACK");
  }
  ~MqttTestClient() {
    mosquitto_disconnect(m_);
    mosquitto_loop_stop(m_, false);
    mosquitto_destroy(m_);
  }
  MqttTestClient(const MqttTestClient&) = delete;
  MqttTestClient& operator=(const MqttTestClient&) = delete;

  // Subscribes (again after every reconnect) and waits for the SUBACK.
  void subscribe(const std::string& topic, int qos = 1) {
    int before;
    {
      std::lock_guard<std::mutex> lk(mu_);
      subs_.emplace_back(topic, qos);
      before = subacks_;
    }
    mosquitto_subscribe(m_, nullptr, topic.c_str(), qos);
    if (!wait_until(
            [&] {
              std::lock_guard<std::mutex> lk(mu_);
              return subacks_ > before;
            },
            std::chrono::seconds(5)))
      throw std::runtime_error("no SUBACK for " + topic);
  }
  // Returns once the broker has acknowledged it (QoS 1), or false after 5 s.
  bool publish(const std::string& topic, const std::string& payload, int qos = 1) {
    int mid = 0;
    if (mosquitto_publish(m_, &mid, topic.c_str(), int(payload.size()), payload.data(), qos,
                          false) != MOSQ_ERR_SUCCESS)
      return false;
    return wait_until(
        [&] {
          std::lock_guard<std::mutex> lk(mu_);
          return std::find(acked_.begin(), acked_.end(), mid) != acked_.end();
        },
        std::chrono::seconds(5));
  }
  bool connected() {
    std::lock_guard<std::mutex> lk(mu_);
    return connected_;
  }
  std::vector<MqttMessage> messages(const std::string& topic = "") {
    std::lock_guard<std::mutex> lk(mu_);
    if (topic.empty()) return msgs_;
    std::vector<MqttMessage> out;
    for (const auto& m : msgs_)
      if (m.topic == topic) out.push_back(m);
    return out;
  }
  // The first message on `topic` whose JSON satisfies `pred`, waiting up to `limit`.
  std::optional<nlohmann::json> wait_json(const std::string& topic,
                                          const std::function<bool(const nlohmann::json&)>& pred,
                                          std::chrono::milliseconds limit) {
    std::optional<nlohmann::json> found;
    wait_until(
        [&] {
          for (const auto& m : messages(topic)) {
            const nlohmann::json j = m.json();
            if (!j.is_discarded() && pred(j)) {
              found = j;
              return true;
            }
          }
          return false;
        },
        limit);
    return found;
  }

  static bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds limit) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until) {
      if (pred()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return pred();
  }

 private:
  mosquitto* m_ = nullptr;
  std::mutex mu_;
  bool connected_ = false;
  int subacks_ = 0;
  std::vector<int> acked_;  // mids of our publishes the broker acknowledged
  std::vector<std::pair<std::string, int>> subs_;
  std::vector<MqttMessage> msgs_;
};

}  // namespace sg::test
