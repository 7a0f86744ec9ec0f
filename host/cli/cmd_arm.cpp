// stereograsp arm --port PATH <action>: talk to the arm controller (armfw on the MCU or
// armfw-emu) over the armlink protocol.
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "angle_arg.hpp"
#include "arm/arm_yaml.hpp"
#include "command.hpp"
#include "length_arg.hpp"
#include "link/arm_client.hpp"

namespace {

using nlohmann::json;
using sg::cli::Failure;

struct ArmOptions {
  std::string port;
  int baud = 115200;
  bool json = false;
  bool wait = false;
  double timeout_s = 30;
  double speed = 1.0;
  std::vector<std::string> joints;
  std::vector<double> pose;  // x y z qw qx qy qz (m, unit quaternion)
  double approach = 0.05, retreat = 0.05;
  bool no_grip = false;
  std::string grip_action;
  std::string config_action;
  std::string config_file;
  bool persist = false;
};

// "0.5" is radians; "30deg" degrees; "0.5rad" radians. Units spelled, never guessed.
float parse_angle(const std::string& s, size_t index) {
  return float(sg::cli::angle_arg(s, "joint value " + std::to_string(index + 1), false, false));
}

json telemetry_json(const armlink_Telemetry& t) {
  json j;
  j["uptime_ms"] = t.uptime_ms;
  j["state"] = sg::link::state_name(t.state);
  j["phase"] = sg::link::phase_name(t.phase);
  j["q"] = std::vector<float>(t.q, t.q + t.q_count);
  j["qd"] = std::vector<float>(t.qd, t.qd + t.qd_count);
  j["q_cmd"] = std::vector<float>(t.q_cmd, t.q_cmd + t.q_cmd_count);
  j["gripper_closed"] = t.gripper_closed;
  j["fault"] = sg::link::fault_name(t.fault);
  j["last_seq"] = t.last_seq;
  j["rx_errors"] = t.rx_errors;
  j["motion_remaining_s"] = t.motion_remaining_s;
  return j;
}

std::string telemetry_line(const armlink_Telemetry& t) {
  char buf[256];
  int n = std::snprintf(buf, sizeof buf, "t=%7.3fs %-8s %-11s q=[", t.uptime_ms / 1000.0,
                        sg::link::state_name(t.state), sg::link::phase_name(t.phase));
  for (pb_size_t i = 0; i < t.q_count && n < 200; ++i)
    n += std::snprintf(buf + n, sizeof buf - n, "%s%+.3f", i ? " " : "", double(t.q[i]));
  std::snprintf(buf + n, sizeof buf - n, "] grip=%s", t.gripper_closed ? "closed" : "open");
  return buf;
}

json config_json(const armfw::ArmConfig& c) {
  json j;
  j["arm_model"] = c.arm_model;
  for (int i = 0; i < c.joint_count; ++i) {
    const armfw::JointConfig& q = c.joints[i];
    j["joints"].push_back({{"a", q.dh.a},
                           {"alpha", q.dh.alpha},
                           {"d", q.dh.d},
                           {"theta_offset", q.dh.theta_offset},
                           {"q_min", q.q_min},
                           {"q_max", q.q_max},
                           {"v_max", q.v_max},
                           {"a_max", q.a_max},
                           {"j_max", q.j_max},
                           {"home", q.home}});
  }
  j["servo_rate_hz"] = c.servo_rate_hz;
  j["telemetry_period_ms"] = c.telemetry_period_ms;
  j["heartbeat_timeout_ms"] = c.heartbeat_timeout_ms;
  return j;
}

void run(const std::string& action, const ArmOptions& o) {
  // Validate everything local before touching the port: bad input executes nothing.
  std::vector<float> q;
  for (size_t i = 0; i < o.joints.size(); ++i) q.push_back(parse_angle(o.joints[i], i));
  std::optional<armfw::ArmConfig> file_cfg;
  if (action == "config" && o.config_action == "set") {
    try {
      file_cfg = sg::arm::load_arm_yaml(o.config_file);
    } catch (const std::exception& e) {
      throw Failure(e.what(), 2);
    }
  }

  json out;
  std::unique_ptr<sg::link::ArmClient> arm;
  try {
    arm = std::make_unique<sg::link::ArmClient>(o.port, sg::link::ClientOptions{.baud = o.baud});
    const sg::link::HelloInfo hi = arm->connect();
    out["controller"] = {{"firmware", hi.firmware_build},
                         {"arm_model", hi.arm_model},
                         {"joints", hi.joint_count},
                         {"protocol", hi.protocol_version},
                         {"heartbeat_timeout_ms", hi.heartbeat_timeout_ms},
                         {"last_fault", sg::link::fault_name(armlink_FaultCode(hi.last_fault))}};
    if (!o.json)
      std::printf("connected: %s, arm %s, %u joints, protocol %u\n", hi.firmware_build.c_str(),
                  hi.arm_model.c_str(), hi.joint_count, hi.protocol_version);

    if (o.wait && !o.json)
      arm->on_telemetry(
          [](const armlink_Telemetry& t) { std::printf("  %s\n", telemetry_line(t).c_str()); });

    sg::link::Result r;
    bool motion = false;
    if (action == "status") {
      auto t = arm->status();
      if (!t) throw Failure("controller on " + o.port + " did not return a status");
      out["status"] = telemetry_json(*t);
      if (!o.json) std::printf("%s\n", telemetry_line(*t).c_str());
      r.ok = true;
    } else if (action == "home") {
      r = arm->home();
      motion = true;
    } else if (action == "move-joints") {
      r = arm->move_joints(q, float(o.speed));
      motion = true;
    } else if (action == "move-pose") {
      armfw::Pose3 p;
      for (int i = 0; i < 3; ++i) p.p[i] = float(o.pose[i]);
      for (int i = 0; i < 4; ++i) p.q[i] = float(o.pose[3 + i]);
      r = arm->move_to_pose(p, float(o.approach), float(o.retreat), !o.no_grip, std::nullopt,
                            float(o.speed));
      motion = true;
    } else if (action == "grip") {
      r = arm->grip(o.grip_action == "close");
    } else if (action == "stop") {
      r = arm->stop();
      motion = true;
    } else if (action == "estop") {
      r = arm->estop();
    } else if (action == "reset") {
      r = arm->reset();
    } else if (action == "config") {
      if (o.config_action == "get") {
        auto c = arm->get_config();
        if (!c) throw Failure("controller on " + o.port + " did not return its configuration");
        out["config"] = config_json(*c);
        if (!o.json) std::printf("%s\n", config_json(*c).dump(2).c_str());
        r.ok = true;
      } else {
        r = arm->set_config(*file_cfg, o.persist);
      }
    }
    out["ok"] = r.ok;
    if (!r.ok) {
      out["reason"] = sg::link::nack_name(r.reason);
      out["detail"] = r.detail;
      if (o.json) std::cout << out.dump() << "\n";
      throw Failure("controller refused " + action + ": " + r.error_text(), 3);
    }
    if (motion && o.wait) {
      auto t = arm->wait_idle(std::chrono::milliseconds(int64_t(o.timeout_s * 1000)));
      if (!t)
        throw Failure(
            action + ": motion did not finish within " + std::to_string(o.timeout_s) + " s", 4);
      out["final"] = telemetry_json(*t);
    }
    const sg::link::LinkStats s = arm->stats();
    out["link"] = {{"frames_tx", s.frames_tx},
                   {"frames_rx", s.frames_rx},
                   {"retransmits", s.retransmits},
                   {"rx_errors", s.rx_errors}};
  } catch (const sg::link::LinkError& e) {
    throw Failure(e.what(), 5);
  }
  if (o.json) {
    std::cout << out.dump() << "\n";
  } else if (action != "status" && !(action == "config" && o.config_action == "get")) {
    std::printf("%s: ok\n", action.c_str());
  }
}

void add_arm(CLI::App& app) {
  auto o = std::make_shared<ArmOptions>();
  CLI::App* arm = app.add_subcommand("arm", "Talk to the arm controller (firmware or armfw-emu)");
  arm->group("Arm");
  arm->add_option(
         "--port", o->port,
         "serial device of the controller (e.g. /dev/ttyAMA0, or the pty armfw-emu printed)")
      ->required();
  arm->add_option("--baud", o->baud, "baud rate")->check(CLI::Range(1200, 4000000));
  arm->add_flag("--json", o->json, "print the result as JSON");
  arm->require_subcommand(1);

  auto add = [&](const char* name, const char* help) {
    CLI::App* s = arm->add_subcommand(name, help);
    s->callback([o, n = std::string(name)] { run(n, *o); });
    return s;
  };
  add("status", "print the arm's state, joint positions and faults");
  auto* home = add("home", "move every joint to its home position");
  home->add_flag("--wait", o->wait, "wait for the motion to finish, printing live telemetry");
  home->add_option("--timeout", o->timeout_s, "seconds to wait with --wait");
  auto* mj = add("move-joints", "joint move: Q1..Q6 in radians (or with a unit: 30deg)");
  mj->add_option("q", o->joints, "joint targets")->required()->expected(1, 6);
  mj->add_option("--speed", o->speed, "fraction of the configured joint limits (0, 1]")
      ->check(CLI::Range(0.01, 1.0));
  mj->add_flag("--wait", o->wait, "wait for the motion to finish, printing live telemetry");
  mj->add_option("--timeout", o->timeout_s, "seconds to wait with --wait");
  auto* mp = add("move-pose", "grasp at a TCP pose in the base frame: X Y Z (m) QW QX QY QZ");
  mp->add_option("pose", o->pose, "x y z qw qx qy qz")->required()->expected(7);
  mp->add_option_function<std::string>(
      "--approach", [o](const std::string& v) { o->approach = sg::cli::metres_arg(v, "approach"); },
      "pre-grasp distance along the tool's -z: metres (a bare number, like the pose) or with a "
      "unit (5cm, 50mm); default 0.05");
  mp->add_option_function<std::string>(
      "--retreat", [o](const std::string& v) { o->retreat = sg::cli::metres_arg(v, "retreat"); },
      "retreat distance along the tool's -z: metres (a bare number) or with a unit; default 0.05");
  mp->add_flag("--no-grip", o->no_grip, "do not close the gripper at the target");
  mp->add_option("--speed", o->speed, "fraction of the configured limits (0, 1]")
      ->check(CLI::Range(0.01, 1.0));
  mp->add_flag("--wait", o->wait, "wait for the sequence to finish, printing live telemetry");
  mp->add_option("--timeout", o->timeout_s, "seconds to wait with --wait");
  auto* grip = add("grip", "open or close the gripper");
  grip->add_option("action", o->grip_action, "open|close")
      ->required()
      ->check(CLI::IsMember({"open", "close"}));
  auto* stop = add("stop", "controlled stop (decelerate to rest)");
  stop->add_flag("--wait", o->wait, "wait until the arm is at rest");
  add("estop", "emergency stop: hold every output immediately (clear with reset)");
  add("reset", "leave ESTOP/FAULT once the cause is gone");
  auto* cfg = add("config", "get or set the controller's configuration");
  cfg->add_option("action", o->config_action, "get|set")
      ->required()
      ->check(CLI::IsMember({"get", "set"}));
  cfg->add_option("file", o->config_file, "arm YAML file (for set)");
  cfg->add_flag("--persist", o->persist, "also write it to the controller's flash");
  cfg->callback([o] {
    if (o->config_action == "set" && o->config_file.empty())
      throw Failure("config set needs an arm file (e.g. firmware/arms/desktop6.yaml)", 2);
    run("config", *o);
  });
}

}  // namespace

SG_CLI_COMMAND(arm, add_arm);
