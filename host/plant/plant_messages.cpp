#include "plant/plant_messages.hpp"

#include <chrono>
#include <cmath>

#include "link/arm_client.hpp"

namespace sg::plant {
namespace {

double r3(double v) {
  return std::round(v * 1000.0) / 1000.0;
}

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

}  // namespace

CellTopics::CellTopics(const std::string& cell) {
  const std::string base = std::string(kTopicRoot) + "/" + cell + "/";
  state = base + "state";
  pose = base + "pose";
  event = base + "event";
  metrics = base + "metrics";
  cmd = base + "cmd";
  reply = base + "cmd/reply";
}

std::string offline_will() {
  return R"({"state":"offline"})";
}

double unix_time() {
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  return r3(std::chrono::duration<double>(now).count());
}

nlohmann::json state_message(const std::string& cell, const daemon::CellStatus& s, double now) {
  nlohmann::json arm = nullptr;
  if (s.arm)
    arm = {{"state", link::state_name(s.arm->state)},
           {"fault", link::fault_name(s.arm->fault)},
           {"gripper_closed", s.arm->gripper_closed}};
  nlohmann::json pose_time = nullptr;
  if (s.pose) pose_time = r3(now - (s.t - s.pose->t));
  return {{"cell", cell},
          {"state", s.state},
          {"online", true},
          {"running", s.running},
          {"model", s.model},
          {"uptime_s", r3(s.t)},
          {"time", r3(now)},
          {"frames", s.frames},
          {"fps", r3(s.fps)},
          {"frames_dropped", s.frames_dropped},
          {"camera_ok", s.camera_ok},
          {"link_up", s.link_up},
          {"grasps", {{"succeeded", s.succeeded}, {"failed", s.failed}}},
          {"last_pose_time", pose_time},
          {"arm", arm}};
}

nlohmann::json pose_message(const std::string& cell, const daemon::PoseEvent& p, double now) {
  nlohmann::json j = p.to_json();
  j["cell"] = cell;
  j["time"] = r3(now);
  return j;
}

nlohmann::json event_message(const std::string& cell, nlohmann::json e, double now) {
  e["cell"] = cell;
  e["time"] = r3(now);
  return e;
}

PlantCommand parse_command(const std::string& payload) {
  PlantCommand c;
  const std::string text = trim(payload);
  if (text.empty()) {
    c.error = "empty command";
    return c;
  }
  if (text.size() > 512) {
    c.error = "command longer than 512 bytes";
    return c;
  }
  if (text.front() != '{') {
    if (text.find_first_of("\r\n") != std::string::npos) {
      c.error = "a plain-text command is one line";
      return c;
    }
    c.line = text;
    return c;
  }
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    c.error = "payload starts with '{' but is not a JSON object";
    return c;
  }
  if (j.contains("id")) c.id = j["id"];
  if (!j.contains("cmd") || !j["cmd"].is_string()) {
    c.error = "JSON command needs \"cmd\": a string";
    return c;
  }
  c.line = trim(j["cmd"].get<std::string>());
  if (j.contains("name")) {
    if (!j["name"].is_string()) {
      c.error = "\"name\" must be a string";
      return c;
    }
    c.line += " " + trim(j["name"].get<std::string>());
  }
  if (c.line.empty()) c.error = "empty command";
  return c;
}

nlohmann::json reply_message(const std::string& cell, const PlantCommand& c, bool ok,
                             const std::string& message, double now) {
  nlohmann::json j = {
      {"cell", cell}, {"cmd", c.line}, {"ok", ok}, {"message", message}, {"time", r3(now)}};
  if (!c.id.is_null()) j["id"] = c.id;
  return j;
}

std::optional<double> grasps_per_hour(const nlohmann::json& state) {
  if (!state.is_object() || !state.contains("grasps") || !state.contains("uptime_s"))
    return std::nullopt;
  const double up = state["uptime_s"].get<double>();
  if (!(up > 0)) return std::nullopt;
  return state["grasps"].value("succeeded", 0) * 3600.0 / up;
}

}  // namespace sg::plant
