// A typed client for the arm controller: connect + version handshake, commands with
// sequence numbers, acknowledgement and retransmission, heartbeats, telemetry callback.
//
//   sg::link::ArmClient arm("/dev/ttyAMA0", {.baud = 115200});
//   sg::link::HelloInfo hi = arm.connect();            // throws LinkError on failure
//   arm.on_telemetry([](const armlink_Telemetry& t) { ... });   // called on the I/O thread
//   sg::link::Result r = arm.move_joints({0, 0.5, 0, 0, 0, 0});
//   if (!r.ok) std::cerr << r.error_text() << "\n";     // NACK with reason and detail
//   arm.wait_idle(std::chrono::seconds(10));
//
// Thread-safe: commands may come from any thread; one I/O thread reads, retransmits and sends
// heartbeats. The MCU executes each command exactly once (see docs/protocol.md).
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "armlink.pb.h"
#include "codec/frame.hpp"
#include "codec/session.hpp"
#include "core/arm_config.hpp"
#include "link/serial_transport.hpp"

namespace sg::link {

struct ClientOptions {
  int baud = 115200;
  unsigned ack_timeout_ms = 120;   // retransmit a command after this long without an answer
  unsigned max_tries = 12;         // then give up with LinkError
  unsigned heartbeat_ms = 100;     // host -> MCU liveness
  unsigned mcu_silence_ms = 1500;  // no frame from the MCU this long: link lost
  unsigned handshake_timeout_ms = 3000;
  // Ask the MCU for this host watchdog (0 = its configured one). connect() refuses a session
  // whose watchdog in force is shorter than two heartbeat periods: the arm would stop between
  // two heartbeats of a healthy host.
  uint32_t watchdog_ms = 0;
};

struct HelloInfo {
  uint32_t protocol_version = 0;
  std::string firmware_build;
  std::string arm_model;
  uint32_t joint_count = 0;
  uint32_t last_fault = 0;
  // The host watchdog the controller applies for this session (ms): the one asked for with
  // ClientOptions::watchdog_ms, clamped to the controller's bounds, or its configured one.
  uint32_t heartbeat_timeout_ms = 0;
};

struct Result {
  bool ok = false;  // Ack (or the data reply of Get*)
  armlink_NackReason reason = armlink_NackReason_NACK_NONE;
  std::string detail;
  armlink_Reply reply = armlink_Reply_init_zero;
  uint32_t seq = 0;
  std::string error_text() const;  // "NACK out_of_limits: q2=3.000 outside [...]"
};

struct LinkStats {
  uint64_t frames_rx = 0, frames_tx = 0, retransmits = 0, rx_errors = 0, duplicate_replies = 0;
  uint64_t telemetry = 0;
};

const char* nack_name(armlink_NackReason r);
const char* state_name(armlink_ArmState s);
const char* phase_name(armlink_MotionPhase p);
const char* fault_name(armlink_FaultCode f);

class ArmClient {
 public:
  ArmClient(const std::string& port, ClientOptions opt = {});
  ~ArmClient();
  ArmClient(const ArmClient&) = delete;
  ArmClient& operator=(const ArmClient&) = delete;

  // Waits for the MCU (READY banner or an answer), then Hello / HelloReply. Throws LinkError.
  HelloInfo connect();

  Result command(const armlink_Command& cmd);  // throws LinkError if the link is lost

  Result move_joints(const std::vector<float>& q, float speed_scale = 1.0f);
  Result move_to_pose(const armfw::Pose3& target, float approach, float retreat, bool grip,
                      const std::optional<armfw::Pose3>& place = std::nullopt,
                      float speed_scale = 1.0f);
  Result grip(bool close);
  Result home();
  Result stop();
  Result estop();
  Result reset();
  Result set_config(const armfw::ArmConfig& cfg, bool persist = false);
  std::optional<armfw::ArmConfig> get_config();
  std::optional<armlink_Telemetry> status();

  void on_telemetry(std::function<void(const armlink_Telemetry&)> cb);
  std::optional<armlink_Telemetry> last_telemetry() const;
  // Waits until telemetry says the arm is at rest (IDLE/STOPPED/ESTOP/FAULT) after motion.
  // Returns the final telemetry, or nullopt on timeout.
  std::optional<armlink_Telemetry> wait_idle(std::chrono::milliseconds timeout);

  LinkStats stats() const;
  // CRC-32C chained over the payloads of every command sent this session, in order, and their
  // count: equal to the MCU's telemetry `command_digest`/`executed` iff each command was
  // executed exactly once, uncorrupted.
  uint32_t command_digest() const {
    std::lock_guard<std::mutex> lk(mu_);
    return digest_;
  }
  uint32_t commands_sent() const {
    std::lock_guard<std::mutex> lk(mu_);
    return sent_commands_;
  }
  bool link_ok() const { return !failed_; }
  const std::string& port() const { return port_; }

 private:
  void io_loop();
  void handle_payload(const uint8_t* p, size_t n);
  void send_frame(const uint8_t* f, size_t n);
  void send_heartbeat();
  uint32_t now_ms() const;

  std::string port_;
  ClientOptions opt_;
  std::unique_ptr<SerialTransport> tx_;
  std::chrono::steady_clock::time_point t0_;

  mutable std::mutex mu_;
  std::condition_variable cv_;
  armlink::HostWindow window_;
  std::map<uint32_t, Result> done_;  // answers waiting for their caller
  std::map<uint32_t, bool> given_up_;
  std::optional<HelloInfo> hello_;
  uint32_t session_id_ = 0;
  bool ready_seen_ = false;
  std::optional<armlink_Telemetry> telemetry_;
  uint64_t telemetry_count_ = 0;
  std::function<void(const armlink_Telemetry&)> telemetry_cb_;
  LinkStats stats_;
  std::string failure_;
  std::atomic<uint64_t> frames_tx_{0};
  std::atomic<bool> failed_{false};
  std::atomic<bool> stop_{false};
  std::mutex write_mu_;
  std::thread io_;
  uint32_t last_rx_ms_ = 0;
  bool rx_seen_ = false;
  uint32_t digest_ = 0;
  uint32_t sent_commands_ = 0;
};

}  // namespace sg::link
