#include "plant/plant_status.hpp"

#include <mosquitto.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <thread>

#include "plant/plant_messages.hpp"

namespace sg::plant {
namespace {

using Clock = std::chrono::steady_clock;

struct Collector {
  std::map<std::string, CellView> cells;
  bool connected = false, subscribed = false;
  std::string refused;

  CellView& cell(const std::string& name) {
    CellView& v = cells[name];
    v.cell = name;
    return v;
  }

  void message(const std::string& topic, const std::string& payload) {
    // stereograsp/<cell>/<kind>
    const size_t a = topic.find('/'), b = topic.find('/', a + 1);
    if (a == std::string::npos || b == std::string::npos) return;
    const std::string name = topic.substr(a + 1, b - a - 1), kind = topic.substr(b + 1);
    const nlohmann::json j = nlohmann::json::parse(payload, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return;
    if (kind == "state") {
      CellView& v = cell(name);
      v.state = j;
      if (j.contains("last_pose_time") && j["last_pose_time"].is_number())
        note_pose(v, j["last_pose_time"].get<double>());
    } else if (kind == "pose") {
      CellView& v = cell(name);
      ++v.poses;
      if (j.contains("time") && j["time"].is_number()) note_pose(v, j["time"].get<double>());
    } else if (kind == "event") {
      CellView& v = cell(name);
      ++v.events;
      v.last_event = j;
    }
  }
  static void note_pose(CellView& v, double t) {
    if (!v.last_pose_time || t > *v.last_pose_time) v.last_pose_time = t;
  }
};

double r3(double v) {
  return std::round(v * 1000.0) / 1000.0;
}

std::string clock_text(double unix_s) {
  const time_t t = static_cast<time_t>(unix_s);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02d:%02d:%02dZ", tm.tm_hour, tm.tm_min, tm.tm_sec);
  return buf;
}

}  // namespace

PlantView collect_plant(const ClientSettings& s, double wait_s) {
  Collector col;
  MosqPtr m = new_client(s, "stereograsp-plant-status-" + std::to_string(::getpid()), &col);
  mosquitto_connect_callback_set(m.get(), [](mosquitto* mq, void* obj, int rc) {
    auto* c = static_cast<Collector*>(obj);
    if (rc != 0) {
      c->refused = mosquitto_connack_string(rc);
      return;
    }
    c->connected = true;
    const char* subs[] = {"stereograsp/+/state", "stereograsp/+/pose", "stereograsp/+/event"};
    mosquitto_subscribe_multiple(mq, nullptr, 3, const_cast<char* const*>(subs), 0, 0, nullptr);
  });
  mosquitto_subscribe_callback_set(m.get(), [](mosquitto*, void* obj, int, int, const int*) {
    static_cast<Collector*>(obj)->subscribed = true;
  });
  mosquitto_message_callback_set(m.get(), [](mosquitto*, void* obj, const mosquitto_message* msg) {
    if (!msg->topic) return;
    static_cast<Collector*>(obj)->message(
        msg->topic, std::string(static_cast<const char*>(msg->payload), size_t(msg->payloadlen)));
  });
  const std::string where = s.broker.to_string();
  int rc = mosquitto_connect(m.get(), s.broker.host.c_str(), s.broker.port, s.keepalive_s);
  if (rc != MOSQ_ERR_SUCCESS)
    throw std::runtime_error("cannot connect to the broker at " + where + ": " + mosq_error(rc));
  const auto give_up = Clock::now() + std::chrono::seconds(5);
  while (!col.subscribed && col.refused.empty() && Clock::now() < give_up) {
    rc = mosquitto_loop(m.get(), 50, 1);
    if (rc != MOSQ_ERR_SUCCESS && col.refused.empty())
      throw std::runtime_error("the broker at " + where +
                               " closed the connection: " + mosq_error(rc));
  }
  if (!col.refused.empty())
    throw std::runtime_error("the broker at " + where + " refused the connection: " + col.refused);
  if (!col.subscribed)
    throw std::runtime_error("the broker at " + where + " did not answer within 5 s");
  const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(wait_s));
  while (Clock::now() < until)
    if (mosquitto_loop(m.get(), 50, 1) != MOSQ_ERR_SUCCESS) break;
  mosquitto_disconnect(m.get());
  PlantView v;
  v.broker = where;
  for (auto& [name, cell] : col.cells) v.cells.push_back(std::move(cell));
  return v;
}

nlohmann::json plant_json(const PlantView& v, double now) {
  nlohmann::json cells = nlohmann::json::array();
  for (const CellView& c : v.cells) {
    const nlohmann::json& st = c.state;
    const bool has = st.is_object();
    const std::string state = has ? st.value("state", "unknown") : "unknown";
    nlohmann::json j = {{"cell", c.cell},
                        {"state", state},
                        {"online", has && state != "offline"},
                        {"model", has ? st.value("model", "") : ""},
                        {"uptime_s", has && st.contains("uptime_s") ? st["uptime_s"] : nullptr},
                        {"state_age_s", has && st.contains("time") && st["time"].is_number()
                                            ? nlohmann::json(r3(now - st["time"].get<double>()))
                                            : nullptr},
                        {"poses_seen", c.poses},
                        {"events_seen", c.events},
                        {"last_event", c.last_event}};
    j["last_pose_time"] = c.last_pose_time ? nlohmann::json(*c.last_pose_time) : nullptr;
    j["last_pose_age_s"] = c.last_pose_time ? nlohmann::json(r3(now - *c.last_pose_time)) : nullptr;
    const auto gph = grasps_per_hour(st);
    j["grasps_per_hour"] = gph ? nlohmann::json(r3(*gph)) : nullptr;
    const bool counted = has && st.contains("grasps");
    j["succeeded"] = counted ? st["grasps"].value("succeeded", 0) : 0;
    j["failed"] = counted ? st["grasps"].value("failed", 0) : 0;
    cells.push_back(std::move(j));
  }
  return {{"broker", v.broker}, {"time", r3(now)}, {"cells", cells}};
}

std::string plant_table(const PlantView& v, double now) {
  const nlohmann::json j = plant_json(v, now);
  std::string out = "plant at " + v.broker + ": " + std::to_string(v.cells.size()) +
                    (v.cells.size() == 1 ? " cell\n" : " cells\n");
  char line[256];
  std::snprintf(line, sizeof line, "%-16s %-8s %-22s %9s %5s %6s %9s\n", "cell", "state",
                "last pose", "grasps/h", "ok", "failed", "uptime");
  out += line;
  for (const auto& c : j["cells"]) {
    std::string pose = "-";
    if (c["last_pose_time"].is_number())
      pose = clock_text(c["last_pose_time"].get<double>()) + " (" +
             std::to_string(static_cast<int>(std::lround(c["last_pose_age_s"].get<double>()))) +
             " s ago)";
    char gph[32] = "-", up[32] = "-";
    if (c["grasps_per_hour"].is_number())
      std::snprintf(gph, sizeof gph, "%.1f", c["grasps_per_hour"].get<double>());
    if (c["uptime_s"].is_number())
      std::snprintf(up, sizeof up, "%.0f s", c["uptime_s"].get<double>());
    std::snprintf(line, sizeof line, "%-16s %-8s %-22s %9s %5d %6d %9s\n",
                  c["cell"].get<std::string>().c_str(), c["state"].get<std::string>().c_str(),
                  pose.c_str(), gph, c["succeeded"].get<int>(), c["failed"].get<int>(), up);
    out += line;
  }
  return out;
}

}  // namespace sg::plant
