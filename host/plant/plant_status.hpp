// `stereograsp plant status`: what the broker knows of every cell. It subscribes to
// stereograsp/+/state (retained: every cell that ever connected, online or not) and to
// stereograsp/+/pose and stereograsp/+/event for `wait_s`, then reports per cell its state, the
// time of its last pose (the newest of the poses seen and the state's last_pose_time) and its
// grasps per hour (plant_messages.hpp: grasps.succeeded / uptime_s * 3600, from the state).
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "plant/mqtt_session.hpp"

namespace sg::plant {

struct CellView {
  std::string cell;
  nlohmann::json state;  // the newest state message (null if only poses/events were seen)
  std::optional<double> last_pose_time;  // unix s
  uint64_t poses = 0, events = 0;        // seen during the wait
  nlohmann::json last_event;             // the newest event seen, or null
};

struct PlantView {
  std::string broker;
  std::vector<CellView> cells;  // sorted by name
};

// Throws std::runtime_error when the broker cannot be reached or refuses the client.
PlantView collect_plant(const ClientSettings& s, double wait_s);

// {"broker", "time", "cells": [{"cell", "state", "online", "model", "uptime_s", "state_age_s",
//  "last_pose_time", "last_pose_age_s", "grasps_per_hour", "succeeded", "failed", "poses_seen",
//  "events_seen", "last_event"}]}
nlohmann::json plant_json(const PlantView& v, double now);
std::string plant_table(const PlantView& v, double now);  // one line per cell, with a header

}  // namespace sg::plant
