#include "track/tracking_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <vector>

#include "station/polar.hpp"
#include "station/station_error.hpp"
#include "track/pointing_controller.hpp"
#include "track/range_reduction.hpp"

namespace sg::track {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double wrap_pi(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

double wrap_2pi(double a) {
  a = std::fmod(a, 2 * kPi);
  return a < 0 ? a + 2 * kPi : a;
}

double rad_per_px(const CameraConfig& c) {
  if (c.exact) return 2.0 / (c.exact->K(0, 0) + c.exact->K(1, 1));
  return c.linear->rad_per_px;
}

}  // namespace

std::string log_header() {
  return "t,hz,v,s,x,y,z,found";
}

std::string log_line(const LogRow& r) {
  char buf[256];
  auto f = [](double x, int prec) {
    if (!std::isfinite(x)) return std::string();
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", prec, x);
    return std::string(b);
  };
  std::snprintf(buf, sizeof buf, "%.6f,%s,%s,%s,%s,%s,%s,%d", r.t, f(r.hz, 10).c_str(),
                f(r.v, 10).c_str(), f(r.s, 5).c_str(), f(r.x, 5).c_str(), f(r.y, 5).c_str(),
                f(r.z, 5).c_str(), r.found ? 1 : 0);
  return buf;
}

LoopResult run_tracking_loop(station::TotalStation& ts, station::CameraClient& camera,
                             Tracker& tracker, const CameraConfig& config, const LoopOptions& o,
                             const std::function<void(const LogRow&)>& row,
                             const std::function<void(const std::string&)>& event) {
  using clock = std::chrono::steady_clock;
  auto say = [&](const std::string& s) {
    if (event) event(s);
  };
  LoopResult res;
  const auto start = clock::now();
  const double vmax = std::min(o.max_speed, station::kMaxVelocity);
  ControllerOptions co;
  co.time_constant_s = o.time_constant_s;
  co.max_speed = vmax;
  co.jump_rad = o.jump_rad;
  co.alpha = o.alpha;
  co.beta = o.beta;
  PointingController ctrl(co);
  double s_last = 0;           // last good distance (0: none yet)
  double s_seed = 0;           // the distance at the start pointing (0: none)
  double hz_unwrapped = kNaN;  // the target's Hz, continuous across 0 / 2 pi for the filter
  bool lost = false, motors = false;
  auto start_motors = [&] {
    if (motors) return;
    try {
      ts.start_controller(station::MotorMode::velocity);
    } catch (const station::ReturnCodeError& e) {
      if (e.code() != 1795) throw;  // MOT_NOT_CONFIG: already running
    }
    motors = true;
  };
  auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - start).count(); };
  RangeOptions ro;
  ro.min_readings = std::max(1, (o.distance_readings + 1) / 2);
  ro.face = o.face;
  RangeReducer ranges(ro);
  const double px = rad_per_px(config);
  // The readings of one point: the line of sight and the distance of each.
  auto read_distances = [&] {
    std::vector<RangeReading> out;
    for (int k = 0; k < o.distance_readings; ++k) {
      ts.do_measure(station::MeasureCommand::def_dist);
      const auto m = ts.get_simple_mea(0);
      ++res.readings;
      if (m.value.distance_valid) out.push_back({m.value.hz, m.value.v, m.value.slope_distance});
    }
    return out;
  };
  try {
    if (o.measure_distance) {
      ts.set_edm_mode(station::EdmMode::single_reflectorless);
      // Where the telescope points at the start (on the target, as a rule): the parallax's
      // distance until the first point has its own.
      const std::vector<RangeReading> at_start = read_distances();
      if (!at_start.empty())
        if (const auto seed = ranges.reduce(at_start, at_start[0].hz, at_start[0].v, 0))
          s_seed = seed->s;
    }
    start_motors();
    ts.set_velocity(0, 0);
    bool was_centred = false;  // the last frame had the target centred (or no distance yet)
    while (elapsed() < o.duration_s && (o.max_frames == 0 || res.frames < o.max_frames)) {
      // 1. The distance readings just before the exposure, when the last frame had the target
      // centred: kept if this frame has it centred too.
      std::vector<RangeReading> readings;
      if (o.measure_distance && was_centred) readings = read_distances();
      was_centred = false;
      // 2. The frame and the target in it.
      const auto grabbed = clock::now();
      const station::CameraFrame f = camera.grab();
      const TrackResult tr = tracker.step(f.image, f.header.t);
      ++res.frames;
      LogRow r;
      r.t = f.header.t;
      r.hz = f.header.hz;
      r.v = f.header.v;
      r.s = r.x = r.y = r.z = kNaN;
      if (!tr.found) {
        if (!lost) {
          ts.set_velocity(0, 0);
          ctrl.reset();
          ++res.lost_events;
          say("t=" + std::to_string(f.header.t) + " s: target lost, motors stopped, searching");
        }
        lost = true;
        row(r);
        continue;
      }
      if (lost) say("t=" + std::to_string(f.header.t) + " s: target found again, tracking");
      lost = false;
      ++res.found;
      const cv::Point2d centre(tr.centre.x, tr.centre.y);
      // The parallax needs the distance: the last good one, else the one at the start.
      auto off =
          pixel_offset(config, f.header.hz, f.header.v, centre, s_last > 0 ? s_last : s_seed);
      if (!off) {
        row(r);
        continue;
      }
      r.found = true;
      double hz_t = wrap_2pi(f.header.hz + off->dhz), v_t = f.header.v + off->dv;
      r.hz = hz_t;
      r.v = v_t;
      // 3. The controller.
      hz_unwrapped =
          std::isfinite(hz_unwrapped) ? hz_unwrapped + wrap_pi(hz_t - hz_unwrapped) : hz_t;
      const double latency = std::chrono::duration<double>(clock::now() - grabbed).count();
      const SpeedCommand cmd =
          ctrl.update(f.header.t, hz_unwrapped, v_t, off->dhz, off->dv, latency);
      if (cmd.position) {
        ++res.jumps;
        say("t=" + std::to_string(f.header.t) + " s: jump of " +
            std::to_string(std::hypot(off->dhz, off->dv)) + " rad, positioning");
        row(r);
        ts.stop_controller(station::StopMode::normal);
        motors = false;
        ts.make_positioning(hz_t, v_t);
        start_motors();
        ts.set_velocity(0, 0);
        continue;
      }
      ts.set_velocity(cmd.hz_speed, cmd.v_speed);
      // 4. The distance: the readings reduced to this exposure, if the target is centred in
      // it (until the first distance: whenever it is found).
      auto centred = [&](const PointingOffset& e) {
        return std::abs(e.dhz) * std::sin(f.header.v) <= o.centred_px * px &&
               std::abs(e.dv) <= o.centred_v_px * px;
      };
      was_centred = o.measure_distance && (s_last == 0 || centred(*off));
      if (!readings.empty() && (s_last == 0 || centred(*off))) {
        // Reduced at the offset of the parallax so far, then again at the range found (the
        // offset moves with the parallax: by ~10 px from none to 10 m).
        auto red = ranges.reduce(readings, f.header.hz, f.header.v, f.header.t, off->dhz, off->dv);
        for (int pass = 0; pass < 2 && red; ++pass) {
          const auto o2 = pixel_offset(config, f.header.hz, f.header.v, centre, red->s);
          if (!o2) {
            red.reset();
            break;
          }
          off = o2;
          if (pass == 0)
            red = ranges.reduce(readings, f.header.hz, f.header.v, f.header.t, off->dhz, off->dv);
        }
        const bool plausible =
            red && (s_last == 0 || std::abs(red->s - s_last) < 0.5 + 0.1 * s_last);
        if (plausible) {
          const bool first = s_last == 0;
          s_last = red->s;
          // The first distance can move the target's angles by the camera's parallax (~10 px
          // from none to 10 m): not a motion of the target, so the controller's filter
          // starts again.
          if (first && std::abs(red->s - s_seed) > 0.05 * red->s) ctrl.reset();
          hz_t = wrap_2pi(f.header.hz + off->dhz);
          v_t = f.header.v + off->dv;
          r.hz = hz_t;
          r.v = v_t;
          if (centred(*off)) {
            r.s = red->s;
            const Eigen::Vector3d X = station::polar_to_local(hz_t, v_t, red->s);
            r.x = X.x();
            r.y = X.y();
            r.z = X.z();
            ++res.distances;
            ranges.add_point(f.header.t, hz_unwrapped + wrap_pi(hz_t - hz_unwrapped), v_t, red->s);
          }
        }
      }
      row(r);
    }
  } catch (const std::exception& e) {
    res.error = e.what();
    say(std::string("stopping: ") + e.what());
  }
  // Stop the motors if the instrument still answers.
  if (motors) {
    try {
      ts.set_velocity(0, 0);
      ts.stop_controller(station::StopMode::normal);
    } catch (const std::exception&) {
    }
  }
  res.duration_s = elapsed();
  res.rate_hz = res.duration_s > 0 ? res.frames / res.duration_s : 0;
  return res;
}

}  // namespace sg::track
