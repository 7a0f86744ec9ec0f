// The cell configuration file (`stereograsp run --config cell.yaml`), OpenCV FileStorage YAML.
// Paths are relative to the folder of the config file. SI units. Sections and defaults:
//
//   camera: { backend: sim, ... }        camera/camera_config.hpp; `sim` renders the demo cell
//   arm_file: arms/desktop6.yaml         the arm's D-H file (reachability IK on the host)
//   calibration: stereo_calibration.yaml calib/stereo_calibration.hpp
//   handeye: handeye.yaml                calib/hand_eye_file.hpp (T_base_cam)
//   model: workpiece.yaml.gz             locate/workpiece_model.hpp
//   link:   { port: /dev/ttyAMA0, baud: 115200, reconnect_max_s: 5 }
//   cell:   { stable_frames: 3, stable_position_m: 0.004, stable_rotation_deg: 2.0,
//             lost_frames: 15, approach_m: 0.05, retreat_m: 0.04, speed: 1.0,
//             grasp_timeout_s: 30, max_attempts: 3, cycles: 0, autostart: 1 }
//                                        cycles 0 = run until stopped; autostart 0 = wait for a
//                                        `start` command (web view, plant bridge)
//   daemon: { queue_depth: 2, camera_timeout_s: 2.0, status_period_s: 1.0, log: "", track: 1 }
//   sim:    { max_frames: 0 }            sim camera: stop delivering after this many frames
//   models: { other: other.yaml.gz }     more workpiece models, for the `model NAME` command
//   web:    { listen: "127.0.0.1:8080", token_file: "" }   the web view (host/web); listen ""
//                                        = off. Not loopback: token_file is required
//   mqtt:   { broker: "", cell: "cell1", username: "", password_file: "",
//             tls: { ca: "", cert: "", key: "" } }         the plant bridge (host/plant);
//                                        broker "" = off, else "HOST:PORT"
//   locate: { z_min_m: 0.4, z_max_m: 1.2, upsample: 1.5, threads: 1, ... }
//                                        every key of locate/locate_option_table.hpp, SI
//                                        (`stereograsp locate --list-options`: keys, defaults,
//                                        ranges); keys left out keep their defaults
//
// Put comments on lines of their own (FileStorage reads "x  # y" as the string "x  # y").
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "camera/camera_config.hpp"
#include "locate/locator.hpp"

namespace sg::daemon {

struct LinkConfig {
  std::string port;  // serial device; empty: given on the command line (--port / --emulator)
  int baud = 115200;
  double reconnect_max_s = 5.0;  // reconnect backoff doubles from 0.2 s up to this
};

struct CellPolicy {
  int stable_frames = 3;             // consecutive poses that must agree before a grasp
  double stable_position_m = 0.004;  // largest spread of the object origin among them
  double stable_rotation_deg = 2.0;  // largest rotation between any of them and the newest
  int lost_frames = 15;              // frames without the part before locate falls back to search
  double approach_m = 0.05, retreat_m = 0.04;
  double speed = 1.0;             // speed scale sent with the grasp (0, 1]
  double grasp_timeout_s = 30.0;  // the grasp sequence must finish within this
  int max_attempts = 3;           // failed grasps of one part before it is reported and skipped
  int cycles = 0;                 // grasps to complete before exiting (0 = run until stopped)
  bool autostart = true;          // false: the cell waits, stopped, for a `start` command
};

struct WebConfig {
  std::string listen;      // "ADDR:PORT" (port 0 picks a free one); empty: no web view
  std::string token_file;  // resolved path; its first line is the bearer token; empty: none
};

struct MqttTls {
  std::string ca, cert, key;  // resolved paths; ca empty: no TLS
};

struct MqttConfig {
  std::string broker;  // "HOST:PORT"; empty: no plant bridge
  std::string cell = "cell1";
  std::string username, password_file;  // password_file resolved; its first line
  MqttTls tls;
};

struct DaemonSettings {
  int queue_depth = 2;            // frames between capture and processing (oldest dropped)
  double camera_timeout_s = 2.0;  // no frame this long: the camera has stopped; reopen it
  double status_period_s = 1.0;   // status line on stdout
  std::string log;                // structured log file; empty = stderr
  bool track = true;              // the next pair from the last parts found (Locator::track)
  // While tracking, every this many pairs the whole image as well (a part that came into view is
  // found; costs one whole-image locate, about 25 tracked pairs' worth); 0: only after a miss.
  int redetect_every = 150;
  // While nothing is found, the whole image's plane-view search (locate.plane_view, far and small
  // parts) runs on every this many pairs only, the first of them included: over an empty table
  // it adds a fifth to three quarters to a pair's cost. 1: every pair; 0: never.
  int plane_view_every = 4;
};

// Whether the whole-image locate of a pair runs the plane view, after `misses` whole-image pairs
// in a row that found nothing (daemon.plane_view_every).
bool plane_view_due(const DaemonSettings& d, int misses);

struct CellConfig {
  std::filesystem::path file;  // where it was read from
  camera::CameraConfig camera;
  std::string arm_file, calibration, handeye, model;  // resolved paths
  LinkConfig link;
  CellPolicy cell;
  DaemonSettings daemon;
  long sim_max_frames = 0;
  std::map<std::string, std::string> models;  // name -> resolved model file (`models:`)
  WebConfig web;
  MqttConfig mqtt;
  locate::LocateOptions locate;  // the `locate:` block over the defaults
};

// Throws std::runtime_error with one line naming the file and the key ("cell.yaml: cell.speed
// must be in (0, 1], got 2"). Referenced files must exist (checked here, read by their loaders).
CellConfig load_cell_config(const std::filesystem::path& file);

}  // namespace sg::daemon
