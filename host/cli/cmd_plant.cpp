// `stereograsp plant status`: every cell the MQTT broker knows (host/plant/plant_status.hpp).
//   stereograsp plant status --mqtt HOST:PORT [--wait SECONDS] [--json]
//                            [--username U --password-file F] [--ca F [--cert F --key F]]
// Exit status: 0, 2 bad arguments, 3 the broker cannot be reached or refuses the client.
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "plant/plant_messages.hpp"
#include "plant/plant_status.hpp"

namespace {

struct StatusArgs {
  sg::daemon::MqttConfig mqtt;
  double wait_s = 1.5;
  bool json = false;
};

void status(const StatusArgs& a) {
  sg::plant::ClientSettings s;
  try {
    s = sg::plant::client_settings(a.mqtt);
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  sg::plant::PlantView v;
  try {
    v = sg::plant::collect_plant(s, a.wait_s);
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 3);
  }
  const double now = sg::plant::unix_time();
  if (a.json)
    std::printf("%s\n", sg::plant::plant_json(v, now).dump(2).c_str());
  else
    std::printf("%s", sg::plant::plant_table(v, now).c_str());
}

void add_plant(CLI::App& app) {
  auto* p = app.add_subcommand("plant", "The plant's MQTT broker: the cells it knows");
  p->group("Cell");
  p->require_subcommand(1);
  auto a = std::make_shared<StatusArgs>();
  auto* c = p->add_subcommand(
      "status", "every cell on the broker: state, last pose time, grasps per hour (docs/plant.md)");
  c->footer(
      "Reads the retained stereograsp/<cell>/state of every cell, and the poses and events "
      "published during --wait. Grasps per hour = grasps.succeeded / uptime_s * 3600, from the "
      "cell's state message.");
  c->add_option("--mqtt", a->mqtt.broker, "broker HOST:PORT")->required();
  c->add_option("--wait", a->wait_s, "seconds to listen for poses and events (default 1.5)")
      ->check(CLI::Range(0.0, 600.0));
  c->add_option("--username", a->mqtt.username, "user name at the broker");
  c->add_option("--password-file", a->mqtt.password_file, "file whose first line is the password")
      ->check(CLI::ExistingFile);
  c->add_option("--ca", a->mqtt.tls.ca, "CA certificate (PEM): connect with TLS")
      ->check(CLI::ExistingFile);
  c->add_option("--cert", a->mqtt.tls.cert, "client certificate (PEM), with --key")
      ->check(CLI::ExistingFile);
  c->add_option("--key", a->mqtt.tls.key, "client key (PEM), with --cert")
      ->check(CLI::ExistingFile);
  c->add_flag("--json", a->json, "one JSON object: {broker, time, cells: [...]}");
  c->callback([a] { status(*a); });
}

}  // namespace

SG_CLI_COMMAND(plant, add_plant);
