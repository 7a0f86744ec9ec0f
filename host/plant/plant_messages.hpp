// What the plant bridge puts on the broker and reads from it (docs/plant.md is the contract):
// the topics of one cell, the JSON of each message, and the parsing of commands.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

#include "daemon/cell_observer.hpp"

namespace sg::plant {

// stereograsp/<cell>/{state,pose,event,metrics,cmd,cmd/reply}
struct CellTopics {
  explicit CellTopics(const std::string& cell);
  std::string state, pose, event, metrics, cmd, reply;
};
inline constexpr const char* kTopicRoot = "stereograsp";

// The last will, set with the broker at connect: exactly {"state":"offline"}, retained.
std::string offline_will();

double unix_time();  // seconds since 1970, wall clock, millisecond resolution

// stereograsp/<cell>/state: {"cell", "state", "online", "running", "model", "uptime_s", "time",
// "frames", "fps", "frames_dropped", "camera_ok", "link_up", "grasps": {"succeeded", "failed"},
// "last_pose_time": unix s | null, "arm": null | {"state", "fault", "gripper_closed"}}.
// `now` is the wall time of the status (the pose time is placed relative to it).
nlohmann::json state_message(const std::string& cell, const daemon::CellStatus& s, double now);
// stereograsp/<cell>/pose: PoseEvent::to_json() plus "cell" and "time".
nlohmann::json pose_message(const std::string& cell, const daemon::PoseEvent& p, double now);
// stereograsp/<cell>/event: the daemon's event ({"t", "event", ...}) plus "cell" and "time".
nlohmann::json event_message(const std::string& cell, nlohmann::json e, double now);

// A command from stereograsp/<cell>/cmd. The payload is either the command line as plain text
// ("estop", "model other") or JSON {"cmd": "model", "name": "other", "id": ...} /
// {"cmd": "model other"}; "id" (any JSON value) is echoed in the reply.
struct PlantCommand {
  std::string line;   // what goes to CellDaemon::command
  nlohmann::json id;  // null when none was given
  std::string error;  // non-empty: the payload is malformed (the reply says so)
};
PlantCommand parse_command(const std::string& payload);

// stereograsp/<cell>/cmd/reply: {"cell", "cmd", "id" (when given), "ok", "message", "time"}.
nlohmann::json reply_message(const std::string& cell, const PlantCommand& c, bool ok,
                             const std::string& message, double now);

// Grasps per hour of a cell, from its state message: grasps.succeeded / uptime_s * 3600.
// nullopt when the message has no counters (offline will) or the uptime is zero.
std::optional<double> grasps_per_hour(const nlohmann::json& state);

}  // namespace sg::plant
