// The plant bridge: a CellObserver that puts the cell on an MQTT broker and takes commands from
// it (topics and payloads: docs/plant.md).
//
//   auto bridge = std::make_shared<sg::plant::PlantBridge>(cfg.mqtt, sg::plant::PlantOptions{},
//   &log); deps.observers.push_back(bridge); sg::daemon::CellDaemon daemon(cfg, std::move(deps),
//   log); bridge->set_command_handler([&](const std::string& c) { return daemon.command(c); });
//   daemon.run(stop);
//   bridge->stop();   // publishes the offline state and disconnects (before the daemon goes)
//
// The observer callbacks only copy into the Outbox (outbox.hpp) and return; one publisher thread
// owns the libmosquitto client and does all the network work. It connects (clean session, last
// will {"state":"offline"} retained on .../state), subscribes to .../cmd, republishes the latest
// state on every (re)connect, and reconnects after a refused or lost connection with a backoff
// doubling from reconnect_min_s up to reconnect_max_s. QoS-1 messages stay queued until the
// broker acknowledges them, so those produced while the broker is away are published after the
// reconnect (up to PlantOptions::queue_capacity; then the oldest are dropped and counted in
// /metrics). Without a broker the cell runs as if there were no bridge.
#pragma once

#include <atomic>
#include <functional>
#include <future>
#include <memory>
#include <string>

#include "daemon/cell_config.hpp"
#include "daemon/cell_observer.hpp"
#include "daemon/json_log.hpp"

namespace sg::plant {

struct PlantOptions {
  double metrics_period_s = 5.0;  // stereograsp/<cell>/metrics
  size_t queue_capacity = 1000;   // QoS-1 messages (events, replies) kept while unacknowledged
  size_t pose_queue = 64;         // poses waiting for the publisher (QoS 0)
  double reconnect_min_s = 0.2, reconnect_max_s = 5.0;
  double command_timeout_s = 30.0;  // a command with no reply from the daemon by then: refused
  int keepalive_s = 10;
};

struct BridgeCounters {
  bool connected = false;
  uint64_t connects = 0;   // successful connections (1 + reconnects)
  uint64_t published = 0;  // messages handed to the broker (all topics)
  uint64_t acked = 0;      // QoS-1 messages acknowledged by the broker
  size_t queued = 0;       // QoS-1 messages not yet acknowledged
  uint64_t dropped = 0;    // QoS-1 messages dropped because the queue was full
  uint64_t poses_dropped = 0;
  uint64_t commands = 0;   // commands received on .../cmd
  std::string last_error;  // why the last connection attempt failed or the connection ended
};

class PlantBridge : public daemon::CellObserver {
 public:
  using CommandFn = std::function<std::future<daemon::CommandReply>(const std::string&)>;

  // Starts the publisher thread (which connects in the background). Throws
  // std::invalid_argument / std::runtime_error on a bad `mqtt:` block (mqtt_session.hpp).
  // `log` (may be null) gets mqtt_connected / mqtt_down / mqtt_refused lines.
  PlantBridge(const daemon::MqttConfig& cfg, PlantOptions opt = {}, daemon::JsonLog* log = nullptr);
  ~PlantBridge() override;  // stop()
  PlantBridge(const PlantBridge&) = delete;
  PlantBridge& operator=(const PlantBridge&) = delete;

  // Where commands from .../cmd go; until set, they are refused ("the cell is not ready").
  void set_command_handler(CommandFn fn);
  // Publishes {"state":"offline", ...} retained, waits up to 2 s for the queue to drain,
  // disconnects and joins the thread. Commands are no longer passed on. Idempotent.
  void stop();

  void on_status(const daemon::CellStatus& s) override;
  void on_pose(const daemon::PoseEvent& p) override;
  void on_event(const nlohmann::json& e) override;

  BridgeCounters counters() const;
  const std::string& cell() const;

  // Test hook: closes the socket under the client without an MQTT DISCONNECT, as a crash would
  // (the broker then publishes the last will); the bridge reconnects as after any loss.
  void drop_connection();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sg::plant
