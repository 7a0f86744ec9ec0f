#include "arm/arm_yaml.hpp"

#include <opencv2/core.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace sg::arm {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& field, const std::string& why) {
  throw std::runtime_error(path + ": " + field + ": " + why);
}

double read_number(const cv::FileNode& node, const std::string& key, const std::string& path,
                   const std::string& where, bool required, double fallback) {
  const cv::FileNode v = node[key];
  if (v.empty() || v.isNone()) {
    if (required) fail(path, where + key, "missing");
    return fallback;
  }
  if (!v.isReal() && !v.isInt()) fail(path, where + key, "not a number");
  return static_cast<double>(v);
}

void read_pose(const cv::FileNode& root, const char* key, const std::string& path, double p[3],
               double q[4]) {
  const cv::FileNode n = root[key];
  if (n.empty() || n.isNone()) return;  // identity
  const cv::FileNode pn = n["position"], qn = n["quaternion"];
  if (!pn.isSeq() || pn.size() != 3) fail(path, std::string(key) + ".position", "need [x, y, z]");
  if (!qn.isSeq() || qn.size() != 4)
    fail(path, std::string(key) + ".quaternion", "need [w, x, y, z]");
  for (int i = 0; i < 3; ++i) p[i] = static_cast<double>(pn[i]);
  for (int i = 0; i < 4; ++i) q[i] = static_cast<double>(qn[i]);
}

void write_pose(cv::FileStorage& fs, const char* key, const armfw::Pose3& p) {
  fs << key << "{";
  fs << "position"
     << "[:" << p.p[0] << p.p[1] << p.p[2] << "]";
  fs << "quaternion"
     << "[:" << p.q[0] << p.q[1] << p.q[2] << p.q[3] << "]";
  fs << "}";
}

}  // namespace

void modified_to_standard(DhRowD rows[armfw::kMaxJoints], double base_p[3], double base_q[4]) {
  // Rx(alpha_0) Tx(a_0) = Tx(a_0) Rx(alpha_0): append to the base.
  const Eigen::Quaterniond q(base_q[0], base_q[1], base_q[2], base_q[3]);
  const Eigen::Vector3d p =
      Eigen::Map<const Eigen::Vector3d>(base_p) + q * Eigen::Vector3d(rows[0].a, 0, 0);
  const Eigen::Quaterniond qb =
      q * Eigen::Quaterniond(Eigen::AngleAxisd(rows[0].alpha, Eigen::Vector3d::UnitX()));
  for (int i = 0; i < 3; ++i) base_p[i] = p[i];
  base_q[0] = qb.w(), base_q[1] = qb.x(), base_q[2] = qb.y(), base_q[3] = qb.z();
  for (int i = 0; i + 1 < armfw::kMaxJoints; ++i) {
    rows[i].a = rows[i + 1].a;
    rows[i].alpha = rows[i + 1].alpha;
  }
  rows[armfw::kMaxJoints - 1].a = 0;
  rows[armfw::kMaxJoints - 1].alpha = 0;
}

armfw::ArmConfig load_arm_yaml(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) fail(path, "file", "not found");
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) fail(path, "file", "not readable as YAML");
  } catch (const cv::Exception&) {
    fail(path, "file", "malformed YAML");
  }
  const cv::FileNode root = fs.root();
  armfw::ArmConfig cfg;
  const std::string model = root["model"].empty() ? "" : static_cast<std::string>(root["model"]);
  if (model.empty()) fail(path, "model", "missing");
  std::snprintf(cfg.arm_model, sizeof cfg.arm_model, "%s", model.c_str());
  std::string convention = "standard";
  if (!root["convention"].empty()) convention = static_cast<std::string>(root["convention"]);
  if (convention != "standard" && convention != "modified")
    fail(path, "convention", "must be standard or modified, got '" + convention + "'");

  const cv::FileNode joints = root["joints"];
  if (!joints.isSeq()) fail(path, "joints", "missing or not a list");
  if (joints.size() != armfw::kMaxJoints)
    fail(path, "joints", "need 6 rows, got " + std::to_string(joints.size()));
  DhRowD rows[armfw::kMaxJoints];
  for (int i = 0; i < armfw::kMaxJoints; ++i) {
    const cv::FileNode j = joints[i];
    const std::string w = "joints[" + std::to_string(i) + "].";
    if (!j.isMap()) fail(path, w.substr(0, w.size() - 1), "not a mapping");
    armfw::JointConfig& jc = cfg.joints[i];
    rows[i] = {read_number(j, "a", path, w, true, 0), read_number(j, "alpha", path, w, true, 0),
               read_number(j, "d", path, w, true, 0),
               read_number(j, "theta_offset", path, w, false, 0)};
    auto num = [&](const char* k, float& dst, bool req) {
      dst = static_cast<float>(read_number(j, k, path, w, req, dst));
    };
    num("q_min", jc.q_min, true);
    num("q_max", jc.q_max, true);
    num("v_max", jc.v_max, false);
    num("a_max", jc.a_max, false);
    num("j_max", jc.j_max, false);
    num("direction", jc.direction, false);
    num("home", jc.home, false);
    num("servo_zero", jc.servo_zero, false);
    num("servo_center_us", jc.servo_center_us, false);
    num("servo_us_per_rad", jc.servo_us_per_rad, false);
    num("servo_min_us", jc.servo_min_us, false);
    num("servo_max_us", jc.servo_max_us, false);
  }
  double bp[3] = {0, 0, 0}, bq[4] = {1, 0, 0, 0}, tp[3] = {0, 0, 0}, tq[4] = {1, 0, 0, 0};
  read_pose(root, "base", path, bp, bq);
  read_pose(root, "tool", path, tp, tq);
  if (convention == "modified") {
    const double n = std::sqrt(bq[0] * bq[0] + bq[1] * bq[1] + bq[2] * bq[2] + bq[3] * bq[3]);
    if (!(std::fabs(n - 1) < 1e-3)) fail(path, "base.quaternion", "not unit length");
    modified_to_standard(rows, bp, bq);
  }
  for (int i = 0; i < armfw::kMaxJoints; ++i)
    cfg.joints[i].dh = {static_cast<float>(rows[i].a), static_cast<float>(rows[i].alpha),
                        static_cast<float>(rows[i].d), static_cast<float>(rows[i].theta_offset)};
  for (int i = 0; i < 3; ++i) {
    cfg.base.p[i] = static_cast<float>(bp[i]);
    cfg.tool.p[i] = static_cast<float>(tp[i]);
  }
  for (int i = 0; i < 4; ++i) {
    cfg.base.q[i] = static_cast<float>(bq[i]);
    cfg.tool.q[i] = static_cast<float>(tq[i]);
  }
  const cv::FileNode g = root["gripper"];
  if (!g.empty() && !g.isNone()) {
    cfg.gripper_open_us =
        static_cast<float>(read_number(g, "open_us", path, "gripper.", false, cfg.gripper_open_us));
    cfg.gripper_closed_us = static_cast<float>(
        read_number(g, "closed_us", path, "gripper.", false, cfg.gripper_closed_us));
    cfg.gripper_time_s =
        static_cast<float>(read_number(g, "time_s", path, "gripper.", false, cfg.gripper_time_s));
  }
  auto u16 = [&](const char* k, uint16_t& dst) {
    const double v = read_number(root, k, path, "", false, dst);
    if (!(v >= 0 && v <= 65535)) fail(path, k, "out of range");
    dst = static_cast<uint16_t>(v);
  };
  u16("servo_rate_hz", cfg.servo_rate_hz);
  u16("telemetry_period_ms", cfg.telemetry_period_ms);
  u16("heartbeat_timeout_ms", cfg.heartbeat_timeout_ms);
  const armfw::ConfigError e = armfw::validate(cfg);
  if (!e.ok) fail(path, e.field, e.reason);
  return cfg;
}

void save_arm_yaml(const armfw::ArmConfig& cfg, const std::string& path) {
  cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  if (!fs.isOpened()) throw std::runtime_error(path + ": file: cannot be written");
  fs << "model" << std::string(cfg.arm_model);
  fs << "convention"
     << "standard";
  fs << "joints"
     << "[";
  for (int i = 0; i < cfg.joint_count; ++i) {
    const armfw::JointConfig& j = cfg.joints[i];
    fs << "{:";
    fs << "a" << j.dh.a << "alpha" << j.dh.alpha << "d" << j.dh.d << "theta_offset"
       << j.dh.theta_offset;
    fs << "q_min" << j.q_min << "q_max" << j.q_max << "v_max" << j.v_max << "a_max" << j.a_max
       << "j_max" << j.j_max << "home" << j.home << "direction" << j.direction;
    fs << "servo_zero" << j.servo_zero << "servo_center_us" << j.servo_center_us
       << "servo_us_per_rad" << j.servo_us_per_rad << "servo_min_us" << j.servo_min_us
       << "servo_max_us" << j.servo_max_us;
    fs << "}";
  }
  fs << "]";
  write_pose(fs, "base", cfg.base);
  write_pose(fs, "tool", cfg.tool);
  fs << "gripper"
     << "{"
     << "open_us" << cfg.gripper_open_us << "closed_us" << cfg.gripper_closed_us << "time_s"
     << cfg.gripper_time_s << "}";
  fs << "servo_rate_hz" << static_cast<int>(cfg.servo_rate_hz);
  fs << "telemetry_period_ms" << static_cast<int>(cfg.telemetry_period_ms);
  fs << "heartbeat_timeout_ms" << static_cast<int>(cfg.heartbeat_timeout_ms);
}

}  // namespace sg::arm
