// The plant bridge and `plant status` over TLS with client certificates (mqtt.tls: ca, cert,
// key), against a broker that requires them. The test makes its own CA with openssl.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>

#include "broker_process.hpp"
#include "child_process.hpp"
#include "mqtt_test_client.hpp"
#include "plant/plant_bridge.hpp"
#include "test_data.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using sg::test::BrokerProcess;
using sg::test::MqttTestClient;

namespace {

// ca.crt, server.{crt,key} (for 127.0.0.1) and client.{crt,key} (CN cellT); false without openssl.
bool make_certificates(const fs::path& d) {
  fs::create_directories(d);
  fs::permissions(d, fs::perms::all);
  const std::string q = " >/dev/null 2>&1";
  const std::string cd = "cd '" + d.string() + "' && ";
  const std::string script =
      cd +
      "openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj /CN=sg-test-ca -keyout ca.key -out "
      "ca.crt" +
      q +
      " && openssl req -newkey rsa:2048 -nodes -subj /CN=127.0.0.1 -keyout server.key -out "
      "server.csr" +
      q + " && printf 'subjectAltName=IP:127.0.0.1\\n' > san.ext" +
      " && openssl x509 -req -in server.csr -CA ca.crt -CAkey ca.key -CAcreateserial -days 2 "
      "-extfile san.ext -out server.crt" +
      q +
      " && openssl req -newkey rsa:2048 -nodes -subj /CN=cellT -keyout client.key -out client.csr" +
      q +
      " && openssl x509 -req -in client.csr -CA ca.crt -CAkey ca.key -CAcreateserial -days 2 -out "
      "client.crt" +
      q + " && chmod 644 *.key *.crt";
  return std::system(script.c_str()) == 0;
}

}  // namespace

TEST(PlantTls, BridgeAndPlantStatusConnectWithClientCertificates) {
  SG_REQUIRE_MOSQUITTO();
  const fs::path d = fs::temp_directory_path() / ("sg-plant-tls-" + std::to_string(getpid()));
  if (!make_certificates(d)) GTEST_SKIP() << "SKIPPED: openssl could not make test certificates";
  BrokerProcess broker(false, "cafile " + (d / "ca.crt").string() + "\ncertfile " +
                                  (d / "server.crt").string() + "\nkeyfile " +
                                  (d / "server.key").string() +
                                  "\nrequire_certificate true\nuse_identity_as_username true\n");
  sg::daemon::MqttConfig cfg;
  cfg.broker = broker.address();
  cfg.cell = "cellT";
  cfg.tls = {(d / "ca.crt").string(), (d / "client.crt").string(), (d / "client.key").string()};
  sg::plant::PlantBridge bridge(cfg);
  sg::daemon::CellStatus s;
  s.t = 7200;
  s.state = "search";
  s.succeeded = 4;
  bridge.on_status(s);
  ASSERT_TRUE(MqttTestClient::wait_until([&] { return bridge.counters().connected; }, 10s))
      << bridge.counters().last_error;

  // plant status with the same CA and a client certificate reads the cell over TLS.
  sg::test::ChildProcess st({sg::test::bin_path("stereograsp").string(), "plant", "status",
                             "--mqtt", broker.address(), "--ca", (d / "ca.crt").string(), "--cert",
                             (d / "client.crt").string(), "--key", (d / "client.key").string(),
                             "--wait", "0.3", "--json"});
  std::string out;
  for (std::string l; !(l = st.read_line(20s)).empty();) out += l + "\n";
  ASSERT_EQ(st.wait(10s), 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
  ASSERT_TRUE(j.is_object()) << out;
  ASSERT_EQ(j["cells"].size(), 1u) << out;
  EXPECT_EQ(j["cells"][0]["cell"], "cellT");
  EXPECT_DOUBLE_EQ(j["cells"][0]["grasps_per_hour"].get<double>(), 2.0);

  // Without a client certificate the broker does not let the cell in.
  sg::daemon::MqttConfig nocert = cfg;
  nocert.tls.cert = nocert.tls.key = "";
  nocert.cell = "cellU";
  sg::plant::PlantOptions opt;
  opt.reconnect_max_s = 0.2;
  sg::plant::PlantBridge refused(nocert, opt);
  ASSERT_TRUE(
      MqttTestClient::wait_until([&] { return !refused.counters().last_error.empty(); }, 10s));
  EXPECT_EQ(refused.counters().connects, 0u) << refused.counters().last_error;
  std::error_code ec;
  fs::remove_all(d, ec);
}
