// The plant bridge's parts that need no broker: addresses, command payloads, messages, the queue.
#include <gtest/gtest.h>

#include <poll.h>

#include <filesystem>
#include <fstream>

#include "plant/broker_address.hpp"
#include "plant/mqtt_session.hpp"
#include "plant/outbox.hpp"
#include "plant/plant_messages.hpp"

using namespace sg::plant;

TEST(PlantAddress, ParsesHostPortAndRefusesTheRest) {
  const BrokerAddress a = parse_broker_address("broker.plant:1884");
  EXPECT_EQ(a.host, "broker.plant");
  EXPECT_EQ(a.port, 1884);
  EXPECT_EQ(parse_broker_address("[::1]:1883").host, "::1");
  EXPECT_EQ(parse_broker_address("[::1]:1883").to_string(), "[::1]:1883");
  for (const char* bad :
       {"", "host", "host:", ":1883", "host:0", "host:70000", "host:x1", "::1:1883"})
    EXPECT_THROW(parse_broker_address(bad), std::invalid_argument) << bad;
  try {
    parse_broker_address("host:abc");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'host:abc'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(check_cell_name("a/b"), std::invalid_argument);
  EXPECT_THROW(check_cell_name("+"), std::invalid_argument);
  EXPECT_NO_THROW(check_cell_name("cell-7"));
}

TEST(PlantCommand, PlainTextAndJsonWithIdAndName) {
  EXPECT_EQ(parse_command(" estop\n").line, "estop");
  EXPECT_TRUE(parse_command("estop").id.is_null());
  const PlantCommand j = parse_command(R"({"cmd": "model", "name": "other", "id": 42})");
  EXPECT_EQ(j.line, "model other");
  EXPECT_EQ(j.id, 42);
  EXPECT_TRUE(j.error.empty());
  EXPECT_EQ(parse_command(R"({"cmd": "model other"})").line, "model other");
  EXPECT_FALSE(parse_command("").error.empty());
  EXPECT_FALSE(parse_command("{not json").error.empty());
  const PlantCommand noc = parse_command(R"({"id": "a"})");
  EXPECT_FALSE(noc.error.empty());
  EXPECT_EQ(noc.id, "a");  // echoed in the refusal
  EXPECT_FALSE(parse_command("stop\nstart").error.empty());
  const nlohmann::json r = reply_message("c1", j, true, "model other", 1.0);
  EXPECT_EQ(r["cmd"], "model other");
  EXPECT_EQ(r["id"], 42);
  EXPECT_EQ(r["ok"], true);
  EXPECT_FALSE(reply_message("c1", parse_command("stop"), true, "", 1).contains("id"));
}

TEST(PlantMessages, TopicsStateAndGraspsPerHour) {
  const CellTopics t("c1");
  EXPECT_EQ(t.state, "stereograsp/c1/state");
  EXPECT_EQ(t.reply, "stereograsp/c1/cmd/reply");
  EXPECT_EQ(nlohmann::json::parse(offline_will()), nlohmann::json({{"state", "offline"}}));
  sg::daemon::CellStatus s;
  s.t = 1800;
  s.state = "monitor";
  s.succeeded = 30;
  s.failed = 2;
  s.pose = sg::daemon::PoseEvent{1795.5, 3, {}};
  const nlohmann::json j = state_message("c1", s, 1000000.0);
  EXPECT_EQ(j["state"], "monitor");
  EXPECT_EQ(j["online"], true);
  EXPECT_DOUBLE_EQ(j["last_pose_time"].get<double>(), 1000000.0 - 4.5);
  EXPECT_TRUE(j["arm"].is_null());
  EXPECT_DOUBLE_EQ(*grasps_per_hour(j), 60.0);
  EXPECT_FALSE(grasps_per_hour(nlohmann::json::parse(offline_will())));
  s.t = 0;
  EXPECT_FALSE(grasps_per_hour(state_message("c1", s, 1.0)));
}

TEST(PlantOutbox, KeepsUnacknowledgedInOrderDropsTheOldestWhenFullAndResends) {
  Outbox box(3, 2);
  for (int i = 1; i <= 5; ++i) box.push_reliable({"t", std::to_string(i)});
  EXPECT_EQ(box.queued(), 3u);
  EXPECT_EQ(box.dropped(), 2u);
  auto sent = box.take_unsent(2);
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(sent[0].msg.payload, "3");
  EXPECT_EQ(sent[1].msg.payload, "4");
  EXPECT_EQ(box.take_unsent(5).size(), 1u);  // only "5" was not sent yet
  box.acked(sent[0].seq);
  EXPECT_EQ(box.queued(), 2u);
  box.resend_all();  // the connection went before "4" and "5" were acknowledged
  sent = box.take_unsent(5);
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(sent[0].msg.payload, "4");
  EXPECT_EQ(sent[1].msg.payload, "5");

  for (int i = 0; i < 3; ++i) box.push_fast({"p", std::to_string(i)});
  EXPECT_EQ(box.fast_dropped(), 1u);
  EXPECT_EQ(box.take_fast().front().payload, "1");
  EXPECT_TRUE(box.take_fast().empty());

  EXPECT_FALSE(box.take_state());
  box.set_state({"s", "a"});
  box.set_state({"s", "b"});
  EXPECT_EQ(box.take_state()->payload, "b");
  EXPECT_FALSE(box.take_state());
  box.state_again();  // a reconnect republishes the newest state
  EXPECT_EQ(box.take_state()->payload, "b");
}

TEST(PlantOutbox, APushMakesTheWakeFdReadableUntilDrained) {
  Outbox box;
  const auto readable = [&] {
    pollfd p{box.wake_fd(), POLLIN, 0};
    return ::poll(&p, 1, 0) == 1;
  };
  EXPECT_FALSE(readable());
  box.push_fast({"p", "1"});
  box.push_reliable({"e", "2"});
  EXPECT_TRUE(readable());
  box.drain_wake();
  EXPECT_FALSE(readable());
  box.set_state({"s", "3"});
  EXPECT_TRUE(readable());
}

TEST(PlantSettings, PasswordFileAndTlsAreCheckedWithTheKeyNamed) {
  namespace fs = std::filesystem;
  const fs::path pw = fs::temp_directory_path() / ("sg-plant-pw-" + std::to_string(getpid()));
  std::ofstream(pw) << "s3cret\r\nignored\n";
  sg::daemon::MqttConfig c;
  c.broker = "localhost:1883";
  c.username = "cell";
  c.password_file = pw.string();
  EXPECT_EQ(client_settings(c).password, "s3cret");
  c.username = "";
  EXPECT_THROW(client_settings(c), std::invalid_argument);
  c.username = "cell";
  std::ofstream(pw) << "\n";
  try {
    client_settings(c);
    ADD_FAILURE() << "an empty password was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mqtt.password_file"), std::string::npos) << e.what();
  }
  fs::remove(pw);
  c.password_file = "";
  c.tls.cert = "client.crt";
  EXPECT_THROW(client_settings(c), std::invalid_argument);  // no key
  c.tls.key = "client.key";
  EXPECT_THROW(client_settings(c), std::invalid_argument);  // no CA
  c.tls = {};
  c.tls.ca = "/nonexistent/ca.crt";
  // libmosquitto itself refuses a CA it cannot read.
  EXPECT_THROW(new_client(client_settings(c), "x", nullptr), std::runtime_error);
}
