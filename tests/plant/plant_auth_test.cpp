// The plant bridge on a broker that asks for passwords and enforces an ACL: the cell logs in
// with mqtt.username + mqtt.password_file; only the dashboard's user may command it.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "broker_process.hpp"
#include "mqtt_test_client.hpp"
#include "plant/plant_bridge.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using sg::test::BrokerProcess;
using sg::test::MqttTestClient;

namespace {

struct AuthFiles {
  fs::path dir = fs::temp_directory_path() / ("sg-plant-auth-" + std::to_string(getpid()));
  fs::path passwd = dir / "passwd", acl = dir / "acl", cell_pw = dir / "cell.pw";
  bool ok = false;
  AuthFiles() {
    fs::create_directories(dir);
    fs::permissions(dir, fs::perms::all);
    ok = true;
    for (const auto& [u, p] : {std::pair{"cellA", "cell-secret"}, std::pair{"hmi", "hmi-secret"},
                               std::pair{"viewer", "viewer-secret"}}) {
      const std::string cmd = "mosquitto_passwd -b " +
                              std::string(fs::exists(passwd) ? "" : "-c ") + passwd.string() + " " +
                              u + " " + p + " >/dev/null 2>&1";
      ok = ok && std::system(cmd.c_str()) == 0;
    }
    std::ofstream(acl) << "user cellA\ntopic readwrite stereograsp/cellA/#\n"
                       << "user hmi\ntopic read stereograsp/#\ntopic write stereograsp/+/cmd\n"
                       << "user viewer\ntopic read stereograsp/#\n";
    std::ofstream(cell_pw) << "cell-secret\n";
    for (const fs::path& f : {passwd, acl, cell_pw})
      fs::permissions(f, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                             fs::perms::others_read);
  }
  ~AuthFiles() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string config() const {
    return "password_file " + passwd.string() + "\nacl_file " + acl.string() + "\n";
  }
};

std::future<sg::daemon::CommandReply> done(const std::string& c) {
  std::promise<sg::daemon::CommandReply> p;
  p.set_value({true, "done: " + c});
  return p.get_future();
}

}  // namespace

TEST(PlantAuth, CellLogsInWithItsPasswordFileAndOnlyTheDashboardMayCommandIt) {
  SG_REQUIRE_MOSQUITTO();
  AuthFiles files;
  if (!files.ok) GTEST_SKIP() << "SKIPPED: mosquitto_passwd is not installed (tools/setup)";
  BrokerProcess broker(false, files.config());

  sg::daemon::MqttConfig cfg;
  cfg.broker = broker.address();
  cfg.cell = "cellA";
  cfg.username = "cellA";
  cfg.password_file = files.cell_pw.string();
  sg::plant::PlantBridge bridge(cfg);
  bridge.set_command_handler(done);
  sg::daemon::CellStatus s;
  s.t = 5;
  s.state = "search";
  bridge.on_status(s);

  MqttTestClient hmi(broker.port(), "", true, "hmi", "hmi-secret");
  hmi.subscribe("stereograsp/cellA/#", 1);
  ASSERT_TRUE(hmi.wait_json(
      "stereograsp/cellA/state", [](const auto& j) { return j.value("online", false); }, 10s))
      << "the cell did not log in: " << bridge.counters().last_error;

  // The viewer may read but not command: the broker drops its command (the ACL); the
  // dashboard's command, sent after it, is the only one answered.
  MqttTestClient viewer(broker.port(), "", true, "viewer", "viewer-secret");
  // (acknowledged, so the broker has handled it before the dashboard's command comes)
  ASSERT_TRUE(viewer.publish("stereograsp/cellA/cmd", R"({"cmd": "estop", "id": "from-viewer"})"));
  hmi.publish("stereograsp/cellA/cmd", R"({"cmd": "estop", "id": "from-hmi"})");
  ASSERT_TRUE(hmi.wait_json(
      "stereograsp/cellA/cmd/reply", [](const auto& j) { return j.value("id", "") == "from-hmi"; },
      10s));
  const auto replies = hmi.messages("stereograsp/cellA/cmd/reply");
  ASSERT_EQ(replies.size(), 1u) << replies.front().payload;
  EXPECT_EQ(bridge.counters().commands, 1u);

  // A wrong password: the broker refuses the cell, which says why and keeps trying.
  const fs::path bad = files.dir / "bad.pw";
  std::ofstream(bad) << "wrong\n";
  cfg.cell = "cellA";
  cfg.password_file = bad.string();
  sg::plant::PlantOptions opt;
  opt.reconnect_max_s = 0.2;
  sg::plant::PlantBridge refused(cfg, opt);
  ASSERT_TRUE(MqttTestClient::wait_until(
      [&] { return refused.counters().last_error.find("refused") != std::string::npos; }, 10s))
      << refused.counters().last_error;
  EXPECT_FALSE(refused.counters().connected);
  EXPECT_EQ(refused.counters().connects, 0u);
}
