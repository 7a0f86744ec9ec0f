#include "emu_config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace sg::station_emu {

double RailScript::at(double t) const {
  if (keys.empty()) return 0.0;
  if (keys.size() == 1) return keys[0].second;
  const double t0 = keys.front().first, t1 = keys.back().first;
  if (loop && t1 > t0 && t > t1) t = t0 + std::fmod(t - t0, t1 - t0);
  if (t <= t0) return keys.front().second;
  if (t >= t1) return keys.back().second;
  for (size_t i = 1; i < keys.size(); ++i) {
    if (t <= keys[i].first) {
      const auto& [ta, sa] = keys[i - 1];
      const auto& [tb, sb] = keys[i];
      return tb > ta ? sa + (sb - sa) * (t - ta) / (tb - ta) : sb;
    }
  }
  return keys.back().second;
}

namespace {

class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path) {
    if (!std::filesystem::is_regular_file(path)) fail("", "no such file");
    try {
      if (!fs_.open(path, cv::FileStorage::READ)) fail("", "cannot open");
    } catch (const cv::Exception&) {
      fail("", "not a YAML/JSON file");
    }
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::runtime_error("scene file " + path_ + (key.empty() ? "" : ": '" + key + "'") + ": " +
                             what);
  }
  cv::FileNode node(const std::string& section, const std::string& key) const {
    return key.empty() ? fs_[section] : fs_[section][key];
  }
  static std::string name(const std::string& section, const std::string& key) {
    return key.empty() ? section : section + "." + key;
  }
  void number(const std::string& section, const std::string& key, double& out) const {
    const cv::FileNode n = node(section, key);
    if (n.empty()) return;
    if (!n.isReal() && !n.isInt()) fail(name(section, key), "is not a number");
    out = double(n);
    if (!std::isfinite(out)) fail(name(section, key), "is not finite");
  }
  void integer(const std::string& section, const std::string& key, long& out) const {
    const cv::FileNode n = node(section, key);
    if (n.empty()) return;
    if (!n.isInt()) fail(name(section, key), "is not an integer");
    out = long(double(n));
  }
  void text(const std::string& section, const std::string& key, std::string& out) const {
    const cv::FileNode n = node(section, key);
    if (n.empty()) return;
    if (!n.isString()) fail(name(section, key), "is not a string");
    out = std::string(n);
  }
  std::vector<double> list(const std::string& section, const std::string& key) const {
    const cv::FileNode n = node(section, key);
    std::vector<double> v;
    if (n.empty()) return v;
    if (!n.isSeq()) fail(name(section, key), "is not a list");
    for (const auto& e : n) {
      if (!e.isReal() && !e.isInt()) fail(name(section, key), "holds a non-number");
      v.push_back(double(e));
    }
    return v;
  }
  void vec3(const std::string& section, const std::string& key, cv::Vec3d& out) const {
    const std::vector<double> v = list(section, key);
    if (v.empty()) return;
    if (v.size() != 3) fail(name(section, key), "must be a list of 3 numbers");
    out = {v[0], v[1], v[2]};
  }
  void positive(const std::string& section, const std::string& key, double& out) const {
    number(section, key, out);
    if (!(out > 0)) fail(name(section, key), "must be positive");
  }

 private:
  std::string path_;
  cv::FileStorage fs_;
};

}  // namespace

EmuConfig load_emu_config(const std::string& path) {
  const Reader r(path);
  EmuConfig c;
  r.text("instrument", "name", c.identity.name);
  if (c.identity.name.find('"') != std::string::npos)
    r.fail("instrument.name", "must not contain a double quote");
  r.integer("instrument", "serial", c.identity.serial);
  long rel = c.identity.release, ver = c.identity.version, sub = c.identity.subversion;
  r.integer("instrument", "release", rel);
  r.integer("instrument", "version", ver);
  r.integer("instrument", "subversion", sub);
  c.identity.release = int(rel);
  c.identity.version = int(ver);
  c.identity.subversion = int(sub);
  r.number("start", "hz", c.start_hz);
  r.number("start", "v", c.start_v);
  r.positive("motors", "max_speed", c.motors.max_speed);
  r.positive("motors", "max_accel", c.motors.max_accel);
  double smm = c.edm.static_const_m * 1e3, tmm = c.edm.tracking_const_m * 1e3;
  double amgon = 0.3;
  r.number("edm", "static_mm", smm);
  r.number("edm", "static_ppm", c.edm.static_ppm);
  r.number("edm", "tracking_mm", tmm);
  r.number("edm", "tracking_ppm", c.edm.tracking_ppm);
  r.positive("edm", "min_range", c.edm.min_range_m);
  r.positive("edm", "max_range", c.edm.max_range_m);
  r.number("edm", "angle_mgon", amgon);
  if (smm < 0 || tmm < 0 || amgon < 0 || c.edm.static_ppm < 0 || c.edm.tracking_ppm < 0)
    r.fail("edm", "noise figures must not be negative");
  c.edm.static_const_m = smm * 1e-3;
  c.edm.tracking_const_m = tmm * 1e-3;
  c.edm.angle_sigma_rad = amgon * 1e-3 * 3.14159265358979323846 / 200.0;
  long w = c.camera.width, h = c.camera.height;
  r.integer("camera", "width", w);
  r.integer("camera", "height", h);
  if (w < 16 || h < 16 || w > 4096 || h > 4096) r.fail("camera", "size must be 16..4096 px");
  c.camera.width = int(w);
  c.camera.height = int(h);
  r.positive("camera", "fov_h_deg", c.camera.fov_h_deg);
  r.positive("camera", "fov_v_deg", c.camera.fov_v_deg);
  if (c.camera.fov_h_deg >= 170 || c.camera.fov_v_deg >= 170)
    r.fail("camera", "field of view must be below 170 deg");
  r.vec3("camera", "offset", c.camera.offset);
  r.number("camera", "fps", c.camera.fps);
  if (!(c.camera.fps >= 0 && c.camera.fps <= 1000))
    r.fail("camera.fps", "must be 0..1000 (0: no limit)");
  r.number("ground_z", "", c.ground_z);
  r.vec3("rail", "start", c.rail_start);
  r.vec3("rail", "end", c.rail_end);
  r.vec3("target", "size", c.target_size);
  if (c.target_size[0] <= 0 || c.target_size[1] <= 0 || c.target_size[2] <= 0)
    r.fail("target.size", "extents must be positive");
  r.text("target", "texture", c.target_texture);
  r.positive("target", "texel_m", c.target_texel_m);
  const std::vector<double> s = r.list("script", "");
  if (!s.empty()) {
    if (s.size() % 2 != 0) r.fail("script", "must hold pairs: time, distance along the rail");
    c.script.keys.clear();
    for (size_t i = 0; i < s.size(); i += 2) {
      if (!c.script.keys.empty() && s[i] < c.script.keys.back().first)
        r.fail("script", "times must not decrease");
      c.script.keys.emplace_back(s[i], s[i + 1]);
    }
  }
  double loop = 0;
  r.number("loop", "", loop);
  c.script.loop = loop != 0;
  return c;
}

}  // namespace sg::station_emu
