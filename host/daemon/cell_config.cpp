#include "daemon/cell_config.hpp"

#include <opencv2/core.hpp>

#include <stdexcept>

#include "locate/locate_option_table.hpp"

namespace sg::daemon {
namespace {

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::runtime_error(where + ": " + what);
}

std::string key_name(const std::string& section, const char* key) {
  return section.empty() ? std::string(key) : section + "." + key;
}

void read_string(const cv::FileNode& n, const std::string& sec, const char* key, std::string& out,
                 const std::string& where) {
  const cv::FileNode v = n[key];
  if (v.empty()) return;
  if (!v.isString()) fail(where, key_name(sec, key) + " must be a string");
  out = static_cast<std::string>(v);
}

template <class T>
void read_number(const cv::FileNode& n, const std::string& sec, const char* key, T& out,
                 const std::string& where) {
  const cv::FileNode v = n[key];
  if (v.empty()) return;
  if (!v.isInt() && !v.isReal()) fail(where, key_name(sec, key) + " must be a number");
  out = static_cast<T>(static_cast<double>(v));
}

template <class T>
void check_range(T v, T lo, T hi, const std::string& key, const std::string& where) {
  if (!(v >= lo && v <= hi))
    fail(where, key + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                    std::to_string(v));
}

std::string resolve(const std::filesystem::path& dir, const std::string& p) {
  if (p.empty()) return p;
  const std::filesystem::path q(p);
  return (q.is_absolute() ? q : dir / q).lexically_normal().string();
}

void require_file(const std::string& key, const std::string& path, const std::string& where) {
  if (path.empty()) fail(where, key + " is required (a file path)");
  if (!std::filesystem::is_regular_file(path)) fail(where, key + ": no such file " + path);
}

}  // namespace

CellConfig load_cell_config(const std::filesystem::path& file) {
  const std::string where = file.string();
  if (!std::filesystem::is_regular_file(file)) fail(where, "no such config file");
  cv::FileStorage fs;
  try {
    fs.open(where, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    fail(where, "not a readable YAML file (" + e.msg + ")");
  }
  if (!fs.isOpened()) fail(where, "not a readable YAML file");
  const cv::FileNode root = fs.root();
  if (!root.isMap()) fail(where, "top level must be a map of sections");

  CellConfig c;
  c.file = file;
  const std::filesystem::path dir = std::filesystem::absolute(file).parent_path();
  c.camera = camera::read_camera_config(fs["camera"], where, dir);
  for (auto [key, out] :
       {std::pair{"arm_file", &c.arm_file}, std::pair{"calibration", &c.calibration},
        std::pair{"handeye", &c.handeye}, std::pair{"model", &c.model}}) {
    read_string(root, "", key, *out, where);
    *out = resolve(dir, *out);
    require_file(key, *out, where);
  }

  const cv::FileNode link = fs["link"];
  read_string(link, "link", "port", c.link.port, where);
  read_number(link, "link", "baud", c.link.baud, where);
  read_number(link, "link", "reconnect_max_s", c.link.reconnect_max_s, where);
  check_range(c.link.baud, 1200, 4000000, "link.baud", where);
  check_range(c.link.reconnect_max_s, 0.2, 600.0, "link.reconnect_max_s", where);

  const cv::FileNode cell = fs["cell"];
  CellPolicy& p = c.cell;
  read_number(cell, "cell", "stable_frames", p.stable_frames, where);
  read_number(cell, "cell", "stable_position_m", p.stable_position_m, where);
  read_number(cell, "cell", "stable_rotation_deg", p.stable_rotation_deg, where);
  read_number(cell, "cell", "lost_frames", p.lost_frames, where);
  read_number(cell, "cell", "approach_m", p.approach_m, where);
  read_number(cell, "cell", "retreat_m", p.retreat_m, where);
  read_number(cell, "cell", "speed", p.speed, where);
  read_number(cell, "cell", "grasp_timeout_s", p.grasp_timeout_s, where);
  read_number(cell, "cell", "max_attempts", p.max_attempts, where);
  read_number(cell, "cell", "cycles", p.cycles, where);
  int autostart = p.autostart ? 1 : 0;
  read_number(cell, "cell", "autostart", autostart, where);
  check_range(autostart, 0, 1, "cell.autostart", where);
  p.autostart = autostart != 0;
  check_range(p.stable_frames, 1, 100, "cell.stable_frames", where);
  check_range(p.stable_position_m, 1e-5, 0.1, "cell.stable_position_m", where);
  check_range(p.stable_rotation_deg, 0.001, 45.0, "cell.stable_rotation_deg", where);
  check_range(p.lost_frames, 1, 10000, "cell.lost_frames", where);
  check_range(p.approach_m, 0.0, 0.3, "cell.approach_m", where);
  check_range(p.retreat_m, 0.0, 0.3, "cell.retreat_m", where);
  check_range(p.speed, 0.01, 1.0, "cell.speed", where);
  check_range(p.grasp_timeout_s, 0.5, 600.0, "cell.grasp_timeout_s", where);
  check_range(p.max_attempts, 1, 100, "cell.max_attempts", where);
  check_range(p.cycles, 0, 1000000, "cell.cycles", where);

  const cv::FileNode dn = fs["daemon"];
  DaemonSettings& d = c.daemon;
  read_number(dn, "daemon", "queue_depth", d.queue_depth, where);
  read_number(dn, "daemon", "camera_timeout_s", d.camera_timeout_s, where);
  read_number(dn, "daemon", "status_period_s", d.status_period_s, where);
  read_string(dn, "daemon", "log", d.log, where);
  int track = d.track ? 1 : 0;
  read_number(dn, "daemon", "track", track, where);
  check_range(track, 0, 1, "daemon.track", where);
  d.track = track != 0;
  read_number(dn, "daemon", "redetect_every", d.redetect_every, where);
  check_range(d.redetect_every, 0, 1000000, "daemon.redetect_every", where);
  read_number(dn, "daemon", "plane_view_every", d.plane_view_every, where);
  check_range(d.plane_view_every, 0, 1000000, "daemon.plane_view_every", where);
  d.log = resolve(dir, d.log);
  check_range(d.queue_depth, 1, 64, "daemon.queue_depth", where);
  check_range(d.camera_timeout_s, 0.05, 600.0, "daemon.camera_timeout_s", where);
  check_range(d.status_period_s, 0.05, 3600.0, "daemon.status_period_s", where);

  read_number(fs["sim"], "sim", "max_frames", c.sim_max_frames, where);
  check_range(c.sim_max_frames, 0L, 1000000000L, "sim.max_frames", where);

  const cv::FileNode models = fs["models"];
  if (!models.empty()) {
    if (!models.isMap()) fail(where, "models must be a map of name: model file");
    for (const cv::FileNode v : models) {
      const std::string key = "models." + v.name();
      if (!v.isString()) fail(where, key + " must be a string (a model file)");
      const std::string path = resolve(dir, static_cast<std::string>(v));
      require_file(key, path, where);
      c.models[v.name()] = path;
    }
  }

  const cv::FileNode web = fs["web"];
  read_string(web, "web", "listen", c.web.listen, where);
  read_string(web, "web", "token_file", c.web.token_file, where);
  c.web.token_file = resolve(dir, c.web.token_file);
  if (!c.web.token_file.empty()) require_file("web.token_file", c.web.token_file, where);

  const cv::FileNode mq = fs["mqtt"];
  read_string(mq, "mqtt", "broker", c.mqtt.broker, where);
  read_string(mq, "mqtt", "cell", c.mqtt.cell, where);
  read_string(mq, "mqtt", "username", c.mqtt.username, where);
  read_string(mq, "mqtt", "password_file", c.mqtt.password_file, where);
  c.mqtt.password_file = resolve(dir, c.mqtt.password_file);
  if (!c.mqtt.password_file.empty())
    require_file("mqtt.password_file", c.mqtt.password_file, where);
  const cv::FileNode tls = mq.empty() ? cv::FileNode() : mq["tls"];
  for (auto [key, out] : {std::pair{"ca", &c.mqtt.tls.ca}, std::pair{"cert", &c.mqtt.tls.cert},
                          std::pair{"key", &c.mqtt.tls.key}}) {
    read_string(tls, "mqtt.tls", key, *out, where);
    *out = resolve(dir, *out);
    if (!out->empty()) require_file(std::string("mqtt.tls.") + key, *out, where);
  }
  if (c.mqtt.cell.empty() || c.mqtt.cell.find_first_of("/+#") != std::string::npos)
    fail(where,
         "mqtt.cell must be a non-empty name without '/', '+' or '#', got '" + c.mqtt.cell + "'");

  const cv::FileNode ln = fs["locate"];
  if (!ln.empty()) {
    if (!ln.isMap()) fail(where, "locate must be a map of locate options");
    for (const cv::FileNode v : ln) {
      const std::string key = v.name();
      if (!locate::find_locate_option(key))
        fail(where, "locate." + key +
                        " is not a locate option (stereograsp locate --list-options lists them)");
      if (!v.isInt() && !v.isReal()) fail(where, "locate." + key + " must be a number");
      try {
        locate::set_locate_option(c.locate, key, static_cast<double>(v));
      } catch (const std::invalid_argument& e) {
        fail(where, std::string("locate.") + e.what());
      }
    }
    try {
      locate::check_locate_options(c.locate);
    } catch (const std::invalid_argument& e) {
      fail(where, std::string("locate.") + e.what());
    }
  }
  return c;
}

bool plane_view_due(const DaemonSettings& d, int misses) {
  return d.plane_view_every > 0 && misses % d.plane_view_every == 0;
}

}  // namespace sg::daemon
