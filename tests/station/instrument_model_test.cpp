// station-emu's instrument model against its specification: EDM noise 1 mm + 1.5 ppm static
// and 3 mm + 1.5 ppm tracking, 0.3 mgon angle noise, distance along the line of sight to the
// scene, motor speed and acceleration limits, and the return codes of bad requests. Statistical
// checks use thousands of samples; the tolerances are several standard errors wide.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "axis.hpp"
#include "edm_model.hpp"
#include "emu_scene.hpp"
#include "instrument.hpp"
#include "station/geocom_fields.hpp"
#include "station/return_codes.hpp"
#include "test_data.hpp"

namespace {

using namespace sg::station_emu;
namespace grc = sg::station::grc;
constexpr double kPi = std::numbers::pi;

struct Stats {
  double mean = 0, sd = 0;
};
Stats stats(const std::vector<double>& x) {
  Stats s;
  for (double v : x) s.mean += v;
  s.mean /= double(x.size());
  for (double v : x) s.sd += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(s.sd / double(x.size() - 1));
  return s;
}

TEST(EdmModel, SigmaFollowsTheDataSheet) {
  const EdmSpec spec;
  EXPECT_NEAR(edm_sigma(spec, 10.0, false), 1e-3 + 1.5e-5, 1e-12);
  EXPECT_NEAR(edm_sigma(spec, 300.0, false), 1e-3 + 4.5e-4, 1e-12);
  EXPECT_NEAR(edm_sigma(spec, 300.0, true), 3e-3 + 4.5e-4, 1e-12);
  EXPECT_NEAR(spec.angle_sigma_rad, 0.3e-3 * kPi / 200, 1e-15);  // 0.3 mgon = 4.71 urad
}

TEST(EdmModel, StaticAndTrackingNoiseMatchTheSpecification) {
  const EdmSpec spec;
  std::mt19937_64 rng(42);
  const int n = 20000;
  for (const bool tracking : {false, true}) {
    for (const double d : {10.0, 300.0}) {
      std::vector<double> x;
      for (int i = 0; i < n; ++i) x.push_back(*edm_measure(spec, d, tracking, rng));
      const Stats s = stats(x);
      const double sigma = edm_sigma(spec, d, tracking);
      EXPECT_NEAR(s.mean, d, 5 * sigma / std::sqrt(n)) << "d " << d << " tracking " << tracking;
      EXPECT_NEAR(s.sd / sigma, 1.0, 0.03) << "d " << d << " tracking " << tracking;
    }
  }
}

TEST(EdmModel, NoDistanceOutsideTheRangeOrWithoutASurface) {
  const EdmSpec spec;
  std::mt19937_64 rng(1);
  EXPECT_FALSE(edm_measure(spec, std::nullopt, false, rng));
  EXPECT_FALSE(edm_measure(spec, 0.5, false, rng));
  EXPECT_FALSE(edm_measure(spec, 600.0, false, rng));
  EXPECT_TRUE(edm_measure(spec, 499.0, false, rng));
}

TEST(SceneModel, DistanceAlongTheLineOfSightHitsTheTargetFace) {
  const EmuConfig cfg;  // target centre at (10, -2, -1.45), 2 cm thick, facing the instrument
  const EmuScene scene(cfg);
  const cv::Vec3d c = scene.target_position(0);
  const double rh = std::hypot(c[0], c[1]);
  const double hz = std::atan2(c[1], c[0]) + 2 * kPi;
  const double v = std::acos(c[2] / cv::norm(c));
  const auto d = scene.distance_along(hz, v, 0);
  ASSERT_TRUE(d);
  // The front face lies 1 cm before the centre, perpendicular to the horizontal sight line.
  EXPECT_NEAR(*d, cv::norm(c) * (1 - 0.01 / rh), 1e-9);
  // Level and 90 deg away from the target: nothing but sky.
  EXPECT_FALSE(scene.distance_along(kPi / 2, kPi / 2, 0));
  // Down at 45 deg: the ground 1.6 m below, at 1.6 * sqrt(2).
  EXPECT_NEAR(*scene.distance_along(kPi / 2, 3 * kPi / 4, 0), 1.6 * std::sqrt(2.0), 1e-9);
}

TEST(SceneModel, TargetMovesAlongTheRailByTheScript) {
  EmuConfig cfg;
  cfg.script.keys = {{0, 0}, {2, 0}, {6, 4}};
  const EmuScene scene(cfg);
  EXPECT_NEAR(scene.target_position(1.0)[1], -2.0, 1e-12);
  EXPECT_NEAR(scene.target_position(4.0)[1], 0.0, 1e-12);  // halfway: 2 m along a 4 m rail
  EXPECT_NEAR(scene.target_position(9.0)[1], 2.0, 1e-12);  // held at the end
  cfg.script.loop = true;
  EXPECT_NEAR(EmuScene(cfg).target_position(10.0)[1], 0.0, 1e-12);  // 10 s = 4 s into the loop
}

// Steps an axis at 1 ms and checks its speed and acceleration stay within the limits.
struct Trace {
  double max_speed = 0, max_accel = 0, t_arrived = -1;
};
Trace run_axis(Axis& a, double seconds) {
  Trace tr;
  const double dt = 1e-3;
  double v_prev = a.velocity();
  for (int i = 1; i <= int(seconds / dt); ++i) {
    a.step(dt);
    tr.max_speed = std::max(tr.max_speed, std::fabs(a.velocity()));
    tr.max_accel = std::max(tr.max_accel, std::fabs(a.velocity() - v_prev) / dt);
    v_prev = a.velocity();
    if (tr.t_arrived < 0 && a.arrived()) tr.t_arrived = i * dt;
  }
  return tr;
}

TEST(AxisModel, LongMoveCruisesAtMaxSpeedWithinTheAccelerationLimit) {
  const AxisLimits lim;  // 200 gon/s, 400 gon/s^2
  Axis a(0.0, lim);
  a.position_to(kPi);
  const Trace tr = run_axis(a, 3.0);
  EXPECT_LE(tr.max_speed, lim.max_speed * (1 + 1e-12));
  EXPECT_GE(tr.max_speed, lim.max_speed * 0.999);
  EXPECT_LE(tr.max_accel, lim.max_accel * (1 + 1e-9));
  // Time-optimal trapezoid: vmax / a + d / vmax = 0.5 s + 1.0 s.
  EXPECT_NEAR(tr.t_arrived, 1.5, 0.03);
  EXPECT_NEAR(a.angle(), kPi, 1e-9);
  EXPECT_EQ(a.velocity(), 0.0);
}

TEST(AxisModel, ShortMoveIsTriangularAndTakesTheShorterWay) {
  const AxisLimits lim;
  Axis a(6.2, lim);
  a.position_to(0.1);  // 0.183 rad forward through 0, not 6.1 rad back
  const Trace tr = run_axis(a, 2.0);
  const double d = 0.1 + (2 * kPi - 6.2);
  EXPECT_NEAR(tr.t_arrived, 2 * std::sqrt(d / lim.max_accel), 0.01);
  EXPECT_LE(tr.max_speed, std::sqrt(lim.max_accel * d) * 1.01);
  EXPECT_LE(tr.max_accel, lim.max_accel * (1 + 1e-9));
  EXPECT_NEAR(a.angle(), 0.1, 1e-9);
}

TEST(AxisModel, VelocityModeRampsAtTheAccelerationLimit) {
  const AxisLimits lim;
  Axis a(1.0, lim);
  a.velocity_to(0.79);
  const Trace up = run_axis(a, 0.1);  // 0.1 s at 2 pi rad/s^2: 0.628 rad/s
  EXPECT_NEAR(a.velocity(), lim.max_accel * 0.1, 1e-9);
  EXPECT_LE(up.max_accel, lim.max_accel * (1 + 1e-9));
  run_axis(a, 0.5);
  EXPECT_NEAR(a.velocity(), 0.79, 1e-12);
  a.hold();
  run_axis(a, 0.2);
  EXPECT_EQ(a.velocity(), 0.0);
  a.velocity_to(100.0);
  run_axis(a, 1.0);
  EXPECT_NEAR(a.velocity(), lim.max_speed, 1e-12);  // clamped
}

// The instrument's GeoCOM server, called directly (no pty).
struct Bench {
  EmuConfig cfg;
  EmuScene scene{cfg};
  Instrument inst{scene, 7};
  double t = 0;
  sg::station::Reply call(const std::string& line) {
    auto r = inst.on_line(line, t);
    for (int i = 0; !r && i < 20000; ++i) {
      t += 1e-3;
      r = inst.step(t);
    }
    if (!r) throw std::runtime_error("no reply to " + line);
    const auto p = sg::station::parse_reply(r->substr(0, r->size() - 2));
    if (!p) throw std::runtime_error("bad reply " + *r);
    return *p;
  }
  int rc(const std::string& line) { return call(line).rc; }
};

TEST(InstrumentModel, BadParametersGetTheRightCodes) {
  Bench b;
  EXPECT_EQ(b.call("garbage").rc, grc::kIvParam);
  EXPECT_EQ(b.call("garbage").trid, 0);
  EXPECT_EQ(b.rc("%R1Q,4242,1:"), 3081);                         // unknown RPC
  EXPECT_EQ(b.rc("%R1Q,2107,1:"), grc::kIvParam);                // missing mode
  EXPECT_EQ(b.rc("%R1Q,2107,1:9"), grc::kIvParam);               // mode out of range
  EXPECT_EQ(b.rc("%R1Q,0,1:1"), grc::kIvParam);                  // NullProc takes nothing
  EXPECT_EQ(b.rc("%R1Q,9027,1:7.0,1.5,0,0,0"), grc::kIvParam);   // Hz >= 2 pi
  EXPECT_EQ(b.rc("%R1Q,9027,1:1.0,-0.1,0,0,0"), grc::kIvParam);  // V < 0
  EXPECT_EQ(b.rc("%R1Q,9027,1:1.0,1.5,3,0,0"), grc::kIvParam);   // PosMode
  EXPECT_EQ(b.rc("%R1Q,9027,1:1.0,1.5,0,0"), grc::kIvParam);     // 4 params
  EXPECT_EQ(b.rc("%R1Q,2020,1:15"), grc::kIvParam);              // EDM mode
  EXPECT_EQ(b.rc("%R1Q,2008,1:2,1"), grc::kIvParam);             // no TMC_MEASURE_PRG 2
  EXPECT_EQ(b.rc("%R1Q,2108,1:-5,1"), grc::kIvParam);            // negative WaitTime
  EXPECT_EQ(b.call("%R1Q,2107,5:1").trid, 5);
}

TEST(InstrumentModel, MotorControllerSequence) {
  Bench b;
  EXPECT_EQ(b.rc("%R1Q,6004,1:0.1,0.0"), grc::kMotNotOconst);  // no controller yet
  EXPECT_EQ(b.rc("%R1Q,6002,1:0"), grc::kMotUnready);          // nothing to stop
  EXPECT_EQ(b.rc("%R1Q,6001,1:1"), grc::kOk);
  EXPECT_EQ(b.rc("%R1Q,6001,1:1"), grc::kMotNotConfig);    // already running
  EXPECT_EQ(b.rc("%R1Q,6004,1:0.80,0.0"), grc::kIvParam);  // beyond 0.79 rad/s
  EXPECT_EQ(b.rc("%R1Q,6004,1:0.0,-0.80"), grc::kIvParam);
  EXPECT_EQ(b.rc("%R1Q,9027,1:1.0,1.5,0,0,0"), grc::kMotBusy);  // positioning while turning
  const double hz0 = b.inst.hz();
  EXPECT_EQ(b.rc("%R1Q,6004,1:0.5,0.0"), grc::kOk);
  for (int i = 0; i < 1000; ++i) b.inst.step(b.t += 1e-3);  // 1 s
  EXPECT_NEAR(b.inst.hz_speed(), 0.5, 1e-12);
  // 1 s at 0.5 rad/s, less the ramp (0.5 / 2 pi s at half speed).
  EXPECT_NEAR(b.inst.hz() - hz0, 0.5 - 0.5 * 0.5 * 0.5 / (2 * kPi), 1e-3);
  EXPECT_EQ(b.rc("%R1Q,6002,1:0"), grc::kOk);  // replies once stopped
  EXPECT_EQ(b.inst.hz_speed(), 0.0);
}

TEST(InstrumentModel, PositioningRepliesOnArrival) {
  Bench b;
  const double t0 = b.t;
  EXPECT_EQ(b.rc("%R1Q,9027,1:3.1415926536,1.5707963268,0,0,0"), grc::kOk);
  EXPECT_NEAR(b.t - t0, 1.5, 0.03);  // half a turn on Hz: the trapezoid of AxisModel
  EXPECT_NEAR(b.inst.hz(), kPi, 1e-9);
  EXPECT_EQ(b.rc("%R1Q,9027,1:3.1415926536,1.5707963268,0,1,0"), grc::kAutNoTarget);  // no prism
}

TEST(InstrumentModel, AngleReadingsCarry03MgonNoise) {
  Bench b;
  ASSERT_EQ(b.rc("%R1Q,9027,1:1.0000000000,1.5707963268,0,0,0"), grc::kOk);  // away from 0 / 2 pi
  std::vector<double> hz, v;
  for (int i = 0; i < 4000; ++i) {
    const auto r = b.call("%R1Q,2107,1:1");
    hz.push_back(*sg::station::reply_double(r, 0));
    v.push_back(*sg::station::reply_double(r, 1));
  }
  const double sigma = 0.3e-3 * kPi / 200;
  for (const auto& x : {hz, v}) {
    const Stats s = stats(x);
    EXPECT_NEAR(s.sd / sigma, 1.0, 0.06);
  }
  EXPECT_NEAR(stats(v).mean, kPi / 2, 4 * sigma / std::sqrt(4000.0));
}

TEST(InstrumentModel, ReflectorlessDistanceStaticAndTracking) {
  Bench b;
  const cv::Vec3d c = b.scene.target_position(0);
  const double hz = std::atan2(c[1], c[0]) + 2 * kPi, v = std::acos(c[2] / cv::norm(c));
  const std::string point = "%R1Q,9027,1:" + sg::station::format_double_field(hz) + "," +
                            sg::station::format_double_field(v) + ",0,0,0";
  ASSERT_EQ(b.rc(point), grc::kOk);
  const double truth = *b.scene.distance_along(b.inst.hz(), b.inst.v(), b.t);
  EXPECT_EQ(b.rc("%R1Q,2108,1:0,1"), grc::kTmcAngleOk);  // nothing measured yet
  // The power-on EDM mode is IR with a prism: no reflector in the scene, no distance.
  EXPECT_EQ(b.rc("%R1Q,2008,1:1,1"), grc::kOk);
  EXPECT_EQ(b.rc("%R1Q,2108,1:0,1"), grc::kTmcAngleOk);
  ASSERT_EQ(b.rc("%R1Q,2020,1:5"), grc::kOk);  // EDM_SINGLE_SRANGE: reflectorless
  const EdmSpec spec;
  for (const bool tracking : {false, true}) {
    std::vector<double> d;
    for (int i = 0; i < 3000; ++i) {
      if (!tracking) {
        EXPECT_EQ(b.rc("%R1Q,2008,1:1,1"), grc::kOk);
      }
      const auto r = b.call(tracking ? "%R1Q,2117,1:" : "%R1Q,2108,1:0,1");
      ASSERT_EQ(r.rc, grc::kOk);
      d.push_back(*sg::station::reply_double(r, 2));
    }
    const Stats s = stats(d);
    const double sigma = edm_sigma(spec, truth, tracking);
    EXPECT_NEAR(s.mean, truth, 5 * sigma / std::sqrt(3000.0)) << "tracking " << tracking;
    EXPECT_NEAR(s.sd / sigma, 1.0, 0.07) << "tracking " << tracking;
  }
}

TEST(InstrumentModel, InjectedCodesKeepValuesOnlyForWarnings) {
  Bench b;
  b.inst.inject(2107, {grc::kTmcAccuracyGuarantee, 1});
  b.inst.inject(5004, {grc::kFatal, -1});
  auto r = b.call("%R1Q,2107,1:1");
  EXPECT_EQ(r.rc, grc::kTmcAccuracyGuarantee);
  EXPECT_EQ(r.values.size(), 2u);
  EXPECT_EQ(b.rc("%R1Q,2107,1:1"), grc::kOk);  // count 1: used up
  r = b.call("%R1Q,5004,1:");
  EXPECT_EQ(r.rc, grc::kFatal);
  EXPECT_TRUE(r.values.empty());
}

}  // namespace

namespace {

TEST(SceneFile, ExampleRailSceneLoadsWithEveryKey) {
  const EmuConfig c =
      load_emu_config(sg::test::source_path("host/station_emu/rail_scene.yaml").string());
  EXPECT_EQ(c.identity.name, "TS16");
  EXPECT_EQ(c.identity.serial, 3012345);
  EXPECT_NEAR(c.start_hz, 6.0864, 1e-12);
  EXPECT_NEAR(c.motors.max_accel, 6.2832, 1e-12);
  EXPECT_NEAR(c.edm.tracking_const_m, 3e-3, 1e-15);
  EXPECT_NEAR(c.edm.angle_sigma_rad, 0.3e-3 * kPi / 200, 1e-15);
  EXPECT_EQ(c.camera.width, 640);
  EXPECT_NEAR(c.camera.offset[1], -0.045, 1e-12);
  EXPECT_NEAR(c.rail_end[1], 2.0, 1e-12);
  EXPECT_EQ(c.target_texture, "baboon");
  ASSERT_EQ(c.script.keys.size(), 7u);
  EXPECT_TRUE(c.script.loop);
  EXPECT_NEAR(c.script.at(10.0), 2.0, 1e-12);         // halfway between (8, 1) and (12, 3)
  EXPECT_NEAR(c.script.at(20.5 + 10.0), 2.0, 1e-12);  // looped
}

TEST(SceneFile, BadKeysNameFileAndKey) {
  auto message = [](const std::string& text) {
    const std::string f = "/tmp/sg-station-scene-" + std::to_string(::getpid()) + ".yaml";
    {
      std::FILE* fp = std::fopen(f.c_str(), "w");
      std::fputs(text.c_str(), fp);
      std::fclose(fp);
    }
    std::string what;
    try {
      load_emu_config(f);
    } catch (const std::runtime_error& e) {
      what = e.what();
    }
    ::unlink(f.c_str());
    return what;
  };
  EXPECT_NE(message("%YAML:1.0\nscript: [ 0.0, 1.0, 2.0 ]\n").find("'script': must hold pairs"),
            std::string::npos);
  EXPECT_NE(message("%YAML:1.0\nscript: [ 2.0, 1.0, 1.0, 0.0 ]\n").find("must not decrease"),
            std::string::npos);
  EXPECT_NE(message("%YAML:1.0\nrail: { start: [ 1, 2 ] }\n").find("'rail.start'"),
            std::string::npos);
  EXPECT_NE(message("%YAML:1.0\ncamera: { width: 8 }\n").find("'camera'"), std::string::npos);
  EXPECT_NE(message("%YAML:1.0\nedm: { static_mm: \"one\" }\n").find("'edm.static_mm'"),
            std::string::npos);
  EXPECT_NE(message("%YAML:1.0\ninstrument: { name: 7 }\n").find("'instrument.name'"),
            std::string::npos);
  EXPECT_THROW(load_emu_config("/nonexistent/scene.yaml"), std::runtime_error);
}

}  // namespace
