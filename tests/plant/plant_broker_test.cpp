// The plant bridge and `stereograsp plant status` against a real Mosquitto broker: the last will
// of a cell killed without disconnecting, two cells in plant status, a broker killed and
// restarted (reconnect, the retained state right again, the bounded QoS-1 queue).
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "broker_process.hpp"
#include "child_process.hpp"
#include "daemon/emulator_process.hpp"
#include "mqtt_test_client.hpp"
#include "plant/plant_bridge.hpp"
#include "test_data.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using sg::test::BrokerProcess;
using sg::test::ChildProcess;
using sg::test::MqttTestClient;

namespace {

// A status as the daemon would give it: `up_s` seconds up, `ok` grasps done, a pose 1 s ago.
sg::daemon::CellStatus status(double up_s, int ok, const std::string& state = "search") {
  sg::daemon::CellStatus s;
  s.t = up_s;
  s.state = state;
  s.model = "part";
  s.succeeded = ok;
  s.pose = sg::daemon::PoseEvent{up_s - 1.0, 7, {}};
  return s;
}

sg::daemon::MqttConfig mqtt(const std::string& broker, const std::string& cell) {
  sg::daemon::MqttConfig c;
  c.broker = broker;
  c.cell = cell;
  return c;
}

// Runs `stereograsp ARGS...`; returns its stdout and sets `status` to its exit status.
std::string stereograsp(const std::vector<std::string>& args, int& status) {
  std::vector<std::string> argv{sg::test::bin_path("stereograsp").string()};
  argv.insert(argv.end(), args.begin(), args.end());
  ChildProcess p(argv);
  std::string out;
  for (;;) {
    const std::string line = p.read_line(20s);
    if (line.empty()) break;
    out += line + "\n";
  }
  status = p.wait(10s);
  return out;
}

}  // namespace

TEST(PlantBroker, KilledCellLeavesItsLastWillAndPlantStatusListsEveryCell) {
  SG_REQUIRE_MOSQUITTO();
  BrokerProcess broker;
  MqttTestClient sub(broker.port());
  sub.subscribe("stereograsp/+/state", 1);

  // Cell "proc": the real `stereograsp run` on the sim cell, its own process.
  sg::daemon::EmulatorProcess emu(sg::test::bin_path("armfw-emu").string());
  const fs::path log = fs::temp_directory_path() / ("sg-plant-proc-" + std::to_string(getpid()));
  ChildProcess run({sg::test::bin_path("stereograsp").string(), "run", "--config",
                    sg::test::source_path("tools/cell-sim/cell.yaml").string(), "--port",
                    emu.port(), "--mqtt", broker.address(), "--cell", "proc", "--log", log.string(),
                    "--json"});
  // Cell "b2": a bridge in this process, told a status by hand (1 h up, 10 grasps).
  sg::plant::PlantBridge b2(mqtt(broker.address(), "b2"));
  b2.on_status(status(3600.0, 10));
  ASSERT_TRUE(sub.wait_json(
      "stereograsp/proc/state", [](const auto& j) { return j.value("online", false); }, 30s))
      << "stereograsp run --mqtt published no state";
  ASSERT_TRUE(sub.wait_json(
      "stereograsp/b2/state", [](const auto& j) { return j.value("online", false); }, 10s));

  int st = -1;
  const std::string out =
      stereograsp({"plant", "status", "--mqtt", broker.address(), "--json", "--wait", "0.5"}, st);
  ASSERT_EQ(st, 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
  ASSERT_TRUE(j.is_object()) << out;
  EXPECT_EQ(j["broker"], broker.address());
  ASSERT_EQ(j["cells"].size(), 2u) << out;
  const nlohmann::json& b = j["cells"][0];
  const nlohmann::json& p = j["cells"][1];
  EXPECT_EQ(b["cell"], "b2");
  EXPECT_EQ(b["state"], "search");
  EXPECT_TRUE(b["online"].get<bool>());
  EXPECT_DOUBLE_EQ(b["grasps_per_hour"].get<double>(), 10.0);
  ASSERT_TRUE(b["last_pose_time"].is_number());
  EXPECT_GE(b["last_pose_age_s"].get<double>(), 0.99);  // the pose came 1 s before the status
  EXPECT_GE(b["state_age_s"].get<double>(), 0.0);
  EXPECT_EQ(p["cell"], "proc");
  EXPECT_TRUE(p["online"].get<bool>());
  EXPECT_NE(p["state"], "offline");
  EXPECT_TRUE(p["uptime_s"].is_number());

  // Killed without a word to the broker: the broker publishes its last will, retained.
  run.signal(SIGKILL);
  run.wait(10s);
  const auto will = sub.wait_json(
      "stereograsp/proc/state", [](const auto& x) { return x.value("state", "") == "offline"; },
      10s);
  ASSERT_TRUE(will) << "no last will";
  EXPECT_EQ(*will, nlohmann::json({{"state", "offline"}}));
  const std::string text = stereograsp({"plant", "status", "--mqtt", broker.address()}, st);
  EXPECT_EQ(st, 0) << text;
  EXPECT_NE(text.find("2 cells"), std::string::npos) << text;
  EXPECT_NE(text.find("offline"), std::string::npos) << text;
  fs::remove(log);

  // No broker there: a clear error and exit status 3.
  const std::string none = stereograsp(
      {"plant", "status", "--mqtt", "127.0.0.1:" + std::to_string(sg::test::free_tcp_port())}, st);
  EXPECT_EQ(st, 3);
}

TEST(PlantBroker, RestartedBrokerGetsTheRetainedStateAgainAndTheQueuedEventsBoundedAndCounted) {
  SG_REQUIRE_MOSQUITTO();
  BrokerProcess broker;
  sg::plant::PlantOptions opt;
  opt.queue_capacity = 10;
  opt.metrics_period_s = 0.3;
  opt.reconnect_max_s = 0.5;
  sg::plant::PlantBridge bridge(mqtt(broker.address(), "r1"), opt);
  bridge.on_status(status(10.0, 1));
  {
    MqttTestClient sub(broker.port());
    sub.subscribe("stereograsp/r1/event", 1);
    for (int i = 1; i <= 3; ++i) bridge.on_event({{"event", "fault"}, {"n", i}});
    ASSERT_TRUE(MqttTestClient::wait_until([&] { return sub.messages().size() == 3; }, 10s));
    EXPECT_EQ(sub.messages()[2].json()["n"], 3);
  }

  // The broker dies; 25 events while it is away: the queue keeps the newest 10.
  broker.stop(SIGKILL);
  ASSERT_TRUE(MqttTestClient::wait_until([&] { return !bridge.counters().connected; }, 10s));
  for (int i = 4; i <= 28; ++i) bridge.on_event({{"event", "fault"}, {"n", i}});
  EXPECT_EQ(bridge.counters().queued, 10u);
  EXPECT_EQ(bridge.counters().dropped, 15u);

  // Restarted on the same port: the bridge reconnects, publishes the 10, republishes the state.
  broker.start();
  ASSERT_TRUE(MqttTestClient::wait_until(
      [&] { return bridge.counters().connects == 2 && bridge.counters().queued == 0; }, 10s))
      << "connects " << bridge.counters().connects << ", queued " << bridge.counters().queued;
  EXPECT_EQ(bridge.counters().acked, 13u);
  MqttTestClient sub(broker.port());
  sub.subscribe("stereograsp/r1/#", 1);
  const auto state = sub.wait_json(
      "stereograsp/r1/state", [](const auto& j) { return j.value("online", false); }, 5s);
  ASSERT_TRUE(state) << "the retained state is not back";
  EXPECT_EQ((*state)["grasps"]["succeeded"], 1);
  EXPECT_TRUE(sub.messages("stereograsp/r1/state").front().retained);
  const auto m = sub.wait_json(
      "stereograsp/r1/metrics", [](const auto& j) { return j.contains("mqtt"); }, 5s);
  ASSERT_TRUE(m);
  EXPECT_EQ((*m)["mqtt"]["dropped"], 15);
  EXPECT_EQ((*m)["mqtt"]["queue_capacity"], 10);
  EXPECT_EQ((*m)["mqtt"]["connects"], 2);

  // The connection cut under the bridge (no DISCONNECT): the will, then the state again.
  bridge.drop_connection();
  ASSERT_TRUE(sub.wait_json(
      "stereograsp/r1/state",
      [](const auto& j) {
        return j == nlohmann::json{{"state", "offline"}};
      },
      10s))
      << "no last will after the connection was cut";
  EXPECT_TRUE(MqttTestClient::wait_until([&] { return bridge.counters().connects == 3; }, 10s));
  EXPECT_TRUE(MqttTestClient::wait_until(
      [&] {
        const auto s = sub.messages("stereograsp/r1/state");
        return !s.empty() && s.back().json().value("online", false);
      },
      10s));
}
