#include "daemon/link_keeper.hpp"

#include <algorithm>
#include <filesystem>

namespace sg::daemon {

LinkKeeper::LinkKeeper(std::string port, int baud, double backoff_max_s, JsonLog& log)
    : port_(std::move(port)), baud_(baud), backoff_max_s_(backoff_max_s), log_(log) {}

link::ArmClient* LinkKeeper::get() {
  if (client_ && client_->link_ok()) return client_.get();
  if (client_) lost("no frame from the controller");
  const auto now = std::chrono::steady_clock::now();
  if (now < next_try_) return nullptr;
  try {
    link::ClientOptions opt;
    opt.baud = baud_;
    // A symlink (udev's /dev/serial/by-id/..., or a test's) is followed anew on every attempt.
    std::error_code ec;
    const std::filesystem::path real = std::filesystem::canonical(port_, ec);
    auto c = std::make_unique<link::ArmClient>(ec ? port_ : real.string(), opt);
    if (cb_) c->on_telemetry(cb_);
    const link::HelloInfo hi = c->connect();
    client_ = std::move(c);
    ++connects_;
    failures_ = 0;
    backoff_s_ = 0.2;
    log_.info("link_up", {{"port", port_},
                          {"firmware", hi.firmware_build},
                          {"arm", hi.arm_model},
                          {"protocol", hi.protocol_version}});
    return client_.get();
  } catch (const std::exception& e) {
    // The first failure and then every tenth are logged, each with the next retry delay.
    if (failures_++ % 10 == 0)
      log_.error("link_down", {{"port", port_},
                               {"error", e.what()},
                               {"retry_in_s", backoff_s_},
                               {"attempt", failures_}});
    next_try_ = now + std::chrono::milliseconds(static_cast<long>(backoff_s_ * 1000));
    backoff_s_ = std::min(backoff_max_s_, backoff_s_ * 2);
    return nullptr;
  }
}

void LinkKeeper::lost(const std::string& why) {
  if (!client_) return;
  ++losses_;
  log_.error("link_lost", {{"port", port_}, {"error", why}, {"retry_in_s", 0.2}});
  client_.reset();
  backoff_s_ = 0.2;
  next_try_ = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
}

}  // namespace sg::daemon
