// Keeps a connection to the arm controller: connects on demand, and after a failure or a lost
// link retries with a backoff that doubles from 0.2 s up to a limit. Never throws.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "daemon/json_log.hpp"
#include "link/arm_client.hpp"

namespace sg::daemon {

class LinkKeeper {
 public:
  LinkKeeper(std::string port, int baud, double backoff_max_s, JsonLog& log);

  // The connected client, or nullptr while the link is down (then a reconnect is attempted
  // when its backoff has run out; the attempt blocks for at most the handshake timeout).
  link::ArmClient* get();
  // Drops the client after an error seen by the caller ("link_lost" is logged once).
  void lost(const std::string& why);
  bool up() const { return client_ != nullptr && client_->link_ok(); }
  int connects() const { return connects_; }
  int losses() const { return losses_; }
  void on_telemetry(std::function<void(const armlink_Telemetry&)> cb) { cb_ = std::move(cb); }

 private:
  std::string port_;
  int baud_;
  double backoff_max_s_, backoff_s_ = 0.2;
  JsonLog& log_;
  std::unique_ptr<link::ArmClient> client_;
  std::chrono::steady_clock::time_point next_try_{};
  std::function<void(const armlink_Telemetry&)> cb_;
  int connects_ = 0, losses_ = 0, failures_ = 0;
};

}  // namespace sg::daemon
