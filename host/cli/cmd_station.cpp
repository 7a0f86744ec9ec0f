// stereograsp station --port PATH [--baud N] [--json] SUBCOMMAND: a robotic total station over
// GeoCOM (host/station). Subcommands: info, angles, point HZ V, measure [--station FILE],
// move --hz-speed R --v-speed R, stop, calibrate-camera --target T.yaml --camera-socket S -o F.
// Angles are radians unless a unit is spelled ("100gon", "90deg", "1.2rad"); speeds rad/s unless
// spelled ("5deg/s", "10gon/s").
//
// Exit status: 0 GRC_OK; 1 an error code, a timeout or a link failure (one line, e.g.
// "AUT_MakePositioning: GRC_IVPARAM (2): invalid parameter"); 2 bad arguments (nothing sent);
// 3 the result was printed but the instrument returned a warning (named on stderr).
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "angle_arg.hpp"
#include "command.hpp"
#include "station/camera_client.hpp"
#include "station/polar.hpp"
#include "station/return_codes.hpp"
#include "station/station_error.hpp"
#include "station/station_pose.hpp"
#include "station/total_station.hpp"
#include "track/camera_calibration.hpp"
#include "track/camera_config.hpp"
#include "track/target.hpp"

namespace {

namespace st = sg::station;
using sg::cli::Failure;

struct StationOptions {
  std::string port;
  int baud = 115200;
  bool json = false;
  std::string hz, v;                                    // point
  std::string hz_speed, v_speed;                        // move
  std::string station_file;                             // measure
  std::string target, out, camera_socket, camera_file;  // calibrate-camera
};

double parse_unit_value(const std::string& text, const char* what, bool per_second) {
  return sg::cli::angle_arg(text, what, per_second);
}

struct Printer {
  bool json;
  std::vector<std::string> warnings;
  void note(const char* call, int rc) {
    if (rc != 0) warnings.push_back(std::string(call) + ": " + st::describe_return_code(rc));
  }
  void out(const nlohmann::json& j, const std::string& text) const {
    if (json) {
      std::cout << j.dump() << "\n";
    } else {
      std::cout << text;
    }
    std::cout.flush();
  }
  void finish() const {
    for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    if (!warnings.empty())
      throw Failure(std::to_string(warnings.size()) + " warning(s) from the instrument", 3);
  }
};

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

void print_angles(Printer& p, const st::Angles& a) {
  p.out({{"hz", a.hz}, {"v", a.v}},
        fmt("hz %.9f rad\nv  %.9f rad\n", a.hz, a.v) + fmt("   (%.5f gon, %.5f gon)\n",
                                                           a.hz * 200 / std::numbers::pi,
                                                           a.v * 200 / std::numbers::pi));
}

// Turns the telescope (aimed at the taught target) over a grid, tracks the target in each frame
// and fits i, k_h, k_v (eqs. 7-8) and the exact camera model (host/track/camera_calibration.hpp).
void calibrate_camera(const StationOptions& o, st::TotalStation& ts) {
  namespace tr = sg::track;
  tr::CameraConfig cfg;
  cfg.exact = tr::camera_from_fov({640, 480}, 15.5 * std::numbers::pi / 180,
                                  11.7 * std::numbers::pi / 180, {0, -0.045, 0});  // TS16
  std::optional<tr::Tracker> tracker;
  try {
    if (!o.camera_file.empty()) cfg = tr::load_camera_config(o.camera_file);
    if (!o.camera_socket.empty()) cfg.socket = o.camera_socket;
    tracker.emplace(tr::load_target(o.target));
  } catch (const std::runtime_error& e) {
    throw Failure(e.what(), 2);
  }
  if (cfg.socket.empty())
    throw Failure("--camera-socket (or a --camera file naming one) is required", 2);
  tr::RotationSamples s;
  try {
    st::CameraClient cam(cfg.socket);
    s = tr::measure_rotations(ts, cam, *tracker);
  } catch (const st::StationError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw Failure(e.what(), 1);
  }
  cfg.image_size = s.image_size;
  if (cfg.exact) cfg.exact->image_size = s.image_size;
  const cv::Point2d centre(0.5 * (s.image_size.width - 1), 0.5 * (s.image_size.height - 1));
  tr::LinearFit lin;
  std::optional<tr::ExactFit> ex;
  try {
    lin = tr::fit_linear(s, centre);
    if (cfg.exact) ex = tr::fit_exact(s, *cfg.exact);
  } catch (const std::invalid_argument& e) {
    throw Failure(
        std::string(e.what()) + " (" + std::to_string(s.missed) + " pointings without the target)",
        1);
  }
  cfg.linear = lin.model;
  if (ex) cfg.exact = ex->model;
  try {
    tr::save_camera_config(o.out, cfg, &lin, ex ? &*ex : nullptr, s.s0);
  } catch (const std::runtime_error& e) {
    throw Failure(e.what(), 1);
  }
  nlohmann::json j{{"samples", s.samples.size()},
                   {"missed", s.missed},
                   {"distance_m", s.s0},
                   {"i_rad_per_px", lin.model.rad_per_px},
                   {"i_px_per_rad", lin.model.px_per_rad()},
                   {"k_h_px", lin.model.k_h},
                   {"k_v_px", lin.model.k_v},
                   {"sigma_i_rad_per_px", lin.sigma_rad_per_px},
                   {"sigma_k_h_px", lin.sigma_k_h},
                   {"sigma_k_v_px", lin.sigma_k_v},
                   {"linear_rms_px", lin.rms_px},
                   {"linear_max_px", lin.max_px},
                   {"out", o.out}};
  if (ex) {
    cv::Vec3d r;
    cv::Rodrigues(ex->model.R_tel_cam, r);
    j["exact"] = {{"fx_px", ex->model.K(0, 0)},
                  {"fy_px", ex->model.K(1, 1)},
                  {"k1", ex->model.D[0]},
                  {"rotation_rad", {r[0], r[1], r[2]}},
                  {"offset_m", {ex->model.offset[0], ex->model.offset[1], ex->model.offset[2]}},
                  {"rms_px", ex->rms_px},
                  {"max_px", ex->max_px}};
  }
  std::cout << (o.json ? j.dump() : j.dump(2)) << "\n";
}

void run(const StationOptions& o, CLI::App& c) {
  if (o.port.empty()) throw Failure("--port is required (the instrument's serial device)", 2);
  Printer p{o.json, {}};
  // Arguments first: nothing is sent when one is bad.
  double hz = 0, v = 0, hz_speed = 0, v_speed = 0;
  st::StationPose pose;
  try {
    if (c.got_subcommand("point")) {
      hz = parse_unit_value(o.hz, "HZ", false);
      v = parse_unit_value(o.v, "V", false);
      st::check_angle("AUT_MakePositioning", "Hz", hz);
      st::check_angle("AUT_MakePositioning", "V", v);
    }
    if (c.got_subcommand("move")) {
      hz_speed = parse_unit_value(o.hz_speed, "--hz-speed", true);
      v_speed = parse_unit_value(o.v_speed, "--v-speed", true);
      st::check_speed("MOT_SetVelocity", "Hz speed", hz_speed);
      st::check_speed("MOT_SetVelocity", "V speed", v_speed);
    }
    if (c.got_subcommand("measure") && !o.station_file.empty())
      pose = st::load_station_pose(o.station_file);
  } catch (const st::ParameterError& e) {
    throw Failure(e.what(), 2);
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const Failure*>(&e)) throw;
    throw Failure(e.what(), 2);
  }

  try {
    st::ClientOptions co;
    co.baud = o.baud;
    st::TotalStation ts(o.port, co);
    if (c.got_subcommand("info")) {
      const auto name = ts.instrument_name();
      const auto no = ts.instrument_no();
      const auto sw = ts.sw_version();
      p.note("CSV_GetInstrumentName", name.rc);
      p.note("CSV_GetInstrumentNo", no.rc);
      p.note("COM_GetSWVersion", sw.rc);
      p.out({{"instrument", name.value}, {"serial", no.value}, {"software", sw.value.text()}},
            "instrument " + name.value + "\nserial     " + std::to_string(no.value) +
                "\nsoftware   " + sw.value.text() + "\n");
    } else if (c.got_subcommand("angles")) {
      const auto a = ts.get_angle5();
      p.note("TMC_GetAngle5", a.rc);
      print_angles(p, a.value);
    } else if (c.got_subcommand("point")) {
      p.note("AUT_MakePositioning", ts.make_positioning(hz, v));
      const auto a = ts.get_angle5();
      p.note("TMC_GetAngle5", a.rc);
      print_angles(p, a.value);
    } else if (c.got_subcommand("measure")) {
      p.note("TMC_SetEdmMode", ts.set_edm_mode(st::EdmMode::single_reflectorless));
      p.note("TMC_DoMeasure", ts.do_measure(st::MeasureCommand::def_dist));
      const auto m = ts.get_simple_mea(1000);
      // Without a distance there is no point: the warning is this command's error.
      if (!m.value.distance_valid) throw st::ReturnCodeError("TMC_GetSimpleMea", m.rc);
      p.note("TMC_GetSimpleMea", m.rc);
      const Eigen::Vector3d X =
          st::polar_to_world(pose, m.value.hz, m.value.v, m.value.slope_distance);
      p.out({{"hz", m.value.hz},
             {"v", m.value.v},
             {"slope_distance", m.value.slope_distance},
             {"x", X.x()},
             {"y", X.y()},
             {"z", X.z()}},
            fmt("hz %.9f rad  v %.9f rad  slope distance %.4f m\n", m.value.hz, m.value.v,
                m.value.slope_distance) +
                fmt("x %.4f m  y %.4f m  z %.4f m\n", X.x(), X.y(), X.z()));
    } else if (c.got_subcommand("move")) {
      try {
        p.note("MOT_StartController", ts.start_controller(st::MotorMode::velocity));
      } catch (const st::ReturnCodeError& e) {
        if (e.code() != st::grc::kMotNotConfig) throw;  // already running: set the new speeds
      }
      p.note("MOT_SetVelocity", ts.set_velocity(hz_speed, v_speed));
      p.out({{"hz_speed", hz_speed}, {"v_speed", v_speed}},
            fmt("turning at hz %.6f rad/s, v %.6f rad/s ('stop' ends it)\n", hz_speed, v_speed));
    } else if (c.got_subcommand("calibrate-camera")) {
      calibrate_camera(o, ts);
    } else if (c.got_subcommand("stop")) {
      p.note("MOT_StopController", ts.stop_controller(st::StopMode::normal));
      const auto a = ts.get_angle5();
      p.note("TMC_GetAngle5", a.rc);
      print_angles(p, a.value);
    }
  } catch (const st::StationError& e) {
    throw Failure(e.what(), 1);
  }
  p.finish();
}

void add_station(CLI::App& app) {
  auto o = std::make_shared<StationOptions>();
  CLI::App* c = app.add_subcommand(
      "station", "Robotic total station over GeoCOM: info, angles, point, measure, move, stop");
  c->group("Station");
  c->fallthrough();  // --json, --port, --baud also after the subcommand's own arguments
  c->require_subcommand(1);
  c->add_option("--port", o->port, "serial device of the instrument (or station-emu's pty)");
  c->add_option("--baud", o->baud, "baud rate (GeoCOM: 19200 or 115200)")
      ->check(CLI::IsMember(
          {1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600}));
  c->add_flag("--json", o->json, "print JSON");

  c->add_subcommand("info", "instrument name, serial number and software version");
  c->add_subcommand("angles", "Hz and V of the telescope (TMC_GetAngle5)");
  CLI::App* point = c->add_subcommand("point", "turn the telescope to HZ V (AUT_MakePositioning)");
  point->add_option("HZ", o->hz, "horizontal angle: rad, or with a unit (100gon, 90deg)")
      ->required();
  point->add_option("V", o->v, "zenith angle: rad, or with a unit (100gon, 90deg)")->required();
  CLI::App* measure =
      c->add_subcommand("measure", "reflectorless distance and the point (x, y, z) of eqs. 9-11");
  measure->add_option("--station", o->station_file,
                      "station file: position and orientation (default: at the origin)");
  CLI::App* move = c->add_subcommand("move", "turn at constant speeds (MOT_SetVelocity)");
  move->add_option("--hz-speed", o->hz_speed, "rad/s (or deg/s, gon/s), |speed| <= 0.79 rad/s")
      ->required();
  move->add_option("--v-speed", o->v_speed, "rad/s (or deg/s, gon/s), |speed| <= 0.79 rad/s")
      ->required();
  c->add_subcommand("stop", "stop turning (MOT_StopController) and print where");
  CLI::App* cal = c->add_subcommand(
      "calibrate-camera", "fit i, k_h, k_v and the exact camera model from motorised rotations");
  cal->add_option("--target", o->target, "taught target file; the telescope aims at it")
      ->required();
  cal->add_option("-o,--out", o->out, "camera file to write (YAML)")->required();
  cal->add_option("--camera-socket", o->camera_socket, "the camera's socket (station-emu)");
  cal->add_option("--camera", o->camera_file,
                  "camera file: socket and the nominal model to start from");
  c->callback([o, c] { run(*o, *c); });
}

}  // namespace

SG_CLI_COMMAND(station, add_station);
