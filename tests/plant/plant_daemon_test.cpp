// The plant bridge on a running daemon (sim camera, the firmware core in armfw-emu over the
// serial protocol) and a real Mosquitto broker started by the test.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include "broker_process.hpp"
#include "daemon/cell_daemon.hpp"
#include "daemon/emulator_process.hpp"
#include "mqtt_test_client.hpp"
#include "plant/plant_bridge.hpp"
#include "pose_json_check.hpp"
#include "sim_cell_fixture.hpp"
#include "test_data.hpp"

namespace fs = std::filesystem;
using namespace sg::daemon;
using namespace std::chrono_literals;
using sg::test::BrokerProcess;
using sg::test::MqttTestClient;

namespace {

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("sg-plant-" + std::to_string(::getpid()) + "-" + name);
}

// A daemon with a plant bridge as its observer, commanded from the broker.
struct BridgedCell {
  sg::test::Cell cell;
  EmulatorProcess emu;
  CellConfig cfg;
  JsonLog log;
  std::shared_ptr<sg::plant::PlantBridge> bridge;
  std::atomic<bool> stop{false};
  std::unique_ptr<CellDaemon> daemon;
  RunReport report;
  std::thread thread;

  BridgedCell(uint64_t seed, const std::string& broker, const std::string& name, int cycles,
              sg::plant::PlantOptions opt = {})
      : cell(seed),
        emu(sg::test::bin_path("armfw-emu").string()),
        log(temp_file(name + ".jsonl").string()) {
    cfg.cell.cycles = cycles;
    cfg.daemon.status_period_s = 0.5;
    cfg.mqtt.broker = broker;
    cfg.mqtt.cell = name;
    bridge = std::make_shared<sg::plant::PlantBridge>(cfg.mqtt, opt, &log);
    CellDeps deps = cell.deps(emu.port());
    deps.observers.push_back(bridge);
    daemon = std::make_unique<CellDaemon>(cfg, std::move(deps), log);
    bridge->set_command_handler([this](const std::string& c) { return daemon->command(c); });
    thread = std::thread([this] { report = daemon->run(stop); });
  }
  RunReport join() {
    if (thread.joinable()) thread.join();
    bridge->stop();
    return report;
  }
  ~BridgedCell() {
    stop = true;
    join();
    fs::remove(temp_file(cfg.mqtt.cell + ".jsonl"));
  }
};

}  // namespace

TEST(PlantDaemon, PublishesRetainedStatePosesGraspEventsAndObeysCommandsFromTheBroker) {
  SG_REQUIRE_MOSQUITTO();
  BrokerProcess broker;
  MqttTestClient sub(broker.port());
  sub.subscribe("stereograsp/t1/#", 1);
  sg::plant::PlantOptions opt;
  opt.metrics_period_s = 1.0;
  BridgedCell c(1, broker.address(), "t1", 0, opt);

  // A grasp: started, then succeeded, at QoS 1 on /event; poses on /pose; /metrics.
  const auto ok = sub.wait_json(
      "stereograsp/t1/event",
      [](const auto& j) { return j.value("event", "") == "grasp_succeeded"; }, 90s);
  ASSERT_TRUE(ok) << "no grasp_succeeded event";
  EXPECT_EQ((*ok)["cell"], "t1");
  EXPECT_EQ((*ok)["object_base"]["position"].size(), 3u);
  EXPECT_GT((*ok)["time"].get<double>(), 1.7e9);
  EXPECT_TRUE(sub.wait_json(
      "stereograsp/t1/event", [](const auto& j) { return j.value("event", "") == "grasp_started"; },
      1s));
  const auto poses = sub.messages("stereograsp/t1/pose");
  ASSERT_FALSE(poses.empty());
  const nlohmann::json p = poses.back().json();
  EXPECT_EQ(p["base"]["position"].size(), 3u);
  EXPECT_EQ(p["camera"]["quaternion"].size(), 4u);
  sg::test::expect_pose_evidence(p, 10);
  const auto m = sub.wait_json(
      "stereograsp/t1/metrics",
      [](const auto& j) { return j.contains("stages") && j["stages"].contains("locate"); }, 5s);
  ASSERT_TRUE(m) << "no metrics";
  EXPECT_GE((*m)["mqtt"]["connects"].get<int>(), 1);
  EXPECT_EQ((*m)["mqtt"]["dropped"], 0);
  EXPECT_GT((*m)["frames"].get<int>(), 0);
  EXPECT_GT((*m)["stages"]["locate"]["n"].get<int>(), 0);

  // E-stop from the plant reaches the emulated arm and is answered, with the id echoed.
  sub.publish("stereograsp/t1/cmd", R"({"cmd": "estop", "id": "e-1"})");
  const auto r = sub.wait_json(
      "stereograsp/t1/cmd/reply", [](const auto& j) { return j.value("id", "") == "e-1"; }, 10s);
  ASSERT_TRUE(r) << "no reply to estop";
  EXPECT_EQ((*r)["cmd"], "estop");
  EXPECT_TRUE((*r)["ok"].get<bool>()) << (*r)["message"];
  const auto es = sub.wait_json(
      "stereograsp/t1/state",
      [](const auto& j) { return j["arm"].is_object() && j["arm"].value("state", "") == "estop"; },
      10s);
  EXPECT_TRUE(es) << "the arm never reported estop";
  // Plain text is a command too; a bad one is refused in the reply, without an id.
  sub.publish("stereograsp/t1/cmd", "jump");
  const auto bad = sub.wait_json(
      "stereograsp/t1/cmd/reply", [](const auto& j) { return j.value("cmd", "") == "jump"; }, 10s);
  ASSERT_TRUE(bad);
  EXPECT_FALSE((*bad)["ok"].get<bool>());
  EXPECT_FALSE(bad->contains("id"));
  sub.publish("stereograsp/t1/cmd", "reset");
  const auto rs = sub.wait_json(
      "stereograsp/t1/cmd/reply", [](const auto& j) { return j.value("cmd", "") == "reset"; }, 10s);
  ASSERT_TRUE(rs);
  EXPECT_TRUE((*rs)["ok"].get<bool>()) << (*rs)["message"];

  // A subscriber that comes later gets the retained state at once.
  {
    MqttTestClient late(broker.port());
    late.subscribe("stereograsp/t1/state", 1);
    ASSERT_TRUE(MqttTestClient::wait_until([&] { return !late.messages().empty(); }, 5s));
    const sg::test::MqttMessage s = late.messages().front();
    EXPECT_TRUE(s.retained);
    const nlohmann::json j = s.json();
    EXPECT_EQ(j["cell"], "t1");
    EXPECT_EQ(j["online"], true);
    EXPECT_GE(j["grasps"]["succeeded"].get<int>(), 1);
    EXPECT_TRUE(j["last_pose_time"].is_number());
  }
  // A clean stop leaves the retained state offline, with the counters.
  c.stop = true;
  c.join();
  MqttTestClient after(broker.port());
  after.subscribe("stereograsp/t1/state", 1);
  ASSERT_TRUE(MqttTestClient::wait_until([&] { return !after.messages().empty(); }, 5s));
  const nlohmann::json off = after.messages().front().json();
  EXPECT_EQ(off["state"], "offline");
  EXPECT_EQ(off["online"], false);
  EXPECT_GE(off["grasps"]["succeeded"].get<int>(), 1);
}

TEST(PlantDaemon, CellGraspsWithTheBrokerDownAndItsEventsArriveWhenTheBrokerIsBack) {
  SG_REQUIRE_MOSQUITTO();
  // The subscriber's session (persistent, QoS 1) survives the broker's restart, so what the
  // bridge publishes after its reconnect reaches it, however the two reconnects interleave.
  BrokerProcess broker(/*persistence=*/true);
  auto sub = std::make_unique<MqttTestClient>(broker.port(), "sg-plant-test-sub", false);
  sub->subscribe("stereograsp/t2/event", 1);
  broker.stop(SIGTERM);

  // The broker is down from the start: the cell grasps all the same.
  sg::plant::PlantOptions opt;
  opt.reconnect_max_s = 0.5;
  BridgedCell c(2, broker.address(), "t2", 1, opt);
  c.thread.join();  // cycles: 1, the daemon ends after its grasp; the bridge goes on
  ASSERT_EQ(c.report.succeeded, 1)
      << (c.report.grasps.empty() ? "no grasp" : c.report.grasps.back().reason);
  const sg::plant::BridgeCounters down = c.bridge->counters();
  EXPECT_FALSE(down.connected);
  EXPECT_EQ(down.connects, 0u);
  EXPECT_GE(down.queued, 2u) << "grasp_started and grasp_succeeded are queued";
  EXPECT_FALSE(down.last_error.empty());

  // Back: the queued events are published after the reconnect, in order.
  broker.start();
  ASSERT_TRUE(MqttTestClient::wait_until([&] { return c.bridge->counters().queued == 0; }, 10s))
      << "queue not drained: " << c.bridge->counters().queued;
  EXPECT_EQ(c.bridge->counters().connects, 1u);
  std::vector<std::string> names;
  ASSERT_TRUE(MqttTestClient::wait_until(
      [&] {
        names.clear();
        for (const auto& m : sub->messages()) names.push_back(m.json().value("event", ""));
        return std::find(names.begin(), names.end(), "grasp_succeeded") != names.end();
      },
      10s))
      << "grasp_succeeded did not arrive after the restart";
  const auto started = std::find(names.begin(), names.end(), "grasp_started");
  EXPECT_LT(started, std::find(names.begin(), names.end(), "grasp_succeeded"));
}
