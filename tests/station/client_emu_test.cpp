// The typed client against station-emu over a real pseudo-terminal: every call, warnings told
// apart from errors, and the emulator's answers to out-of-range values sent raw.
#include <gtest/gtest.h>

#include <unistd.h>
#include <chrono>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <thread>

#include "station/return_codes.hpp"
#include "station/station_error.hpp"
#include "station_emu_fixture.hpp"

namespace {

using namespace sg::station;
using sg::test::StationEmu;
constexpr double kPi = std::numbers::pi;
constexpr double kAngleTol = 30e-6;  // > 6 sigma of 0.3 mgon

TEST(EmuClient, IdentityCalls) {
  StationEmu emu;
  TotalStation ts(emu.port);
  EXPECT_EQ(ts.null_proc(), grc::kOk);
  const auto name = ts.instrument_name();
  EXPECT_EQ(name.rc, grc::kOk);
  EXPECT_EQ(name.value, "TS16");
  EXPECT_EQ(ts.instrument_no().value, 3012345);
  EXPECT_EQ(ts.sw_version().value.text(), "7.20.1");
  EXPECT_EQ(ts.client().discarded(), 0u);
}

TEST(EmuClient, AnglesAndPositioning) {
  StationEmu emu;
  TotalStation ts(emu.port);
  const auto a0 = ts.get_angle5();
  EXPECT_NEAR(a0.value.v, kPi / 2, kAngleTol);
  EXPECT_EQ(ts.make_positioning(2.0, 1.4), grc::kOk);
  const auto a = ts.get_angle5(InclineMode::measure);
  EXPECT_NEAR(a.value.hz, 2.0, kAngleTol);
  EXPECT_NEAR(a.value.v, 1.4, kAngleTol);
  const auto full = ts.get_angle1();
  EXPECT_NEAR(full.value.hz, 2.0, kAngleTol);
  EXPECT_NEAR(full.value.angle_accuracy, 0.3e-3 * kPi / 200, 1e-9);
  EXPECT_EQ(full.value.face, 0);
  EXPECT_GT(full.value.angle_time, 0);
  // Face II: V beyond pi.
  EXPECT_EQ(ts.make_positioning(5.0, 4.5), grc::kOk);
  EXPECT_EQ(ts.get_angle1().value.face, 1);
}

TEST(EmuClient, VelocityControllerTurnsAndStops) {
  StationEmu emu;
  TotalStation ts(emu.port);
  EXPECT_THROW(ts.set_velocity(0.1, 0), ReturnCodeError);  // MOT_NOT_OCONST: no controller
  ASSERT_EQ(ts.make_positioning(1.0, 1.5), grc::kOk);      // away from the 0 / 2 pi seam
  EXPECT_EQ(ts.start_controller(MotorMode::velocity), grc::kOk);
  EXPECT_EQ(ts.set_velocity(0.3, -0.1), grc::kOk);
  const double h0 = ts.get_angle5().value.hz;
  double h1 = h0;
  for (int i = 0; i < 100 && h1 - h0 < 0.05; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    h1 = ts.get_angle5().value.hz;
  }
  EXPECT_GT(h1 - h0, 0.05) << "Hz turns clockwise at a positive speed";
  EXPECT_EQ(ts.stop_controller(StopMode::normal), grc::kOk);
  const double hs = ts.get_angle5().value.hz;
  EXPECT_NEAR(ts.get_angle5().value.hz, hs, kAngleTol) << "stands still after the stop";
  try {
    ts.stop_controller();
    FAIL() << "a second stop must fail";
  } catch (const ReturnCodeError& e) {
    EXPECT_EQ(e.code(), grc::kMotUnready);
    EXPECT_STREQ(e.what(),
                 "MOT_StopController: MOT_UNREADY (1792): motorisation not ready (no controller "
                 "running)");
  }
}

TEST(EmuClient, ReflectorlessMeasurement) {
  StationEmu emu;
  TotalStation ts(emu.port);
  // The default scene's target: centre (10, -2, -1.45) in the instrument frame.
  const double hz = std::atan2(-2.0, 10.0) + 2 * kPi;
  const double v = std::acos(-1.45 / std::sqrt(100 + 4 + 1.45 * 1.45));
  EXPECT_EQ(ts.make_positioning(hz, v), grc::kOk);
  EXPECT_EQ(ts.set_edm_mode(EdmMode::single_reflectorless), grc::kOk);
  EXPECT_EQ(ts.do_measure(MeasureCommand::def_dist), grc::kOk);
  const auto m = ts.get_simple_mea(500);
  EXPECT_EQ(m.rc, grc::kOk);
  ASSERT_TRUE(m.value.distance_valid);
  const double truth = std::sqrt(100 + 4 + 1.45 * 1.45) * (1 - 0.01 / std::sqrt(104.0));
  EXPECT_NEAR(m.value.slope_distance, truth, 6 * 1.02e-3);
  const auto q = ts.quick_dist();
  ASSERT_TRUE(q.value.distance_valid);
  EXPECT_NEAR(q.value.slope_distance, truth, 6 * 3.02e-3);
  EXPECT_EQ(ts.do_measure(MeasureCommand::clear), grc::kOk);
  // After TMC_CLEAR: angles only, a warning, values kept.
  const auto w = ts.get_simple_mea(0);
  EXPECT_EQ(w.rc, grc::kTmcAngleOk);
  EXPECT_FALSE(w.value.distance_valid);
  EXPECT_NEAR(w.value.hz, hz, kAngleTol);
}

TEST(EmuClient, WarningsReturnValuesErrorsThrow) {
  StationEmu emu({"--inject", "2107:1284:1", "--inject", "9027:8707:1", "--inject", "2003:1290"});
  TotalStation ts(emu.port);
  const auto a = ts.get_angle5();
  EXPECT_EQ(a.rc, grc::kTmcAccuracyGuarantee);  // info: values valid
  EXPECT_NEAR(a.value.v, kPi / 2, kAngleTol);
  EXPECT_EQ(ts.get_angle5().rc, grc::kOk);
  try {
    ts.make_positioning(1.0, 1.0);
    FAIL() << "AUT_MOTOR_ERROR must throw";
  } catch (const ReturnCodeError& e) {
    EXPECT_EQ(e.code(), grc::kAutMotorError);
    EXPECT_STREQ(e.what(), "AUT_MakePositioning: AUT_MOTOR_ERROR (8707): motorisation error");
  }
  EXPECT_THROW(ts.get_angle1(), ReturnCodeError);
}

TEST(EmuClient, EmulatorRefusesOutOfRangeValuesSentRaw) {
  StationEmu emu;
  GeoComClient c(emu.port);
  EXPECT_EQ(c.call(calls::kStartController, {"1"}).rc, grc::kOk);
  EXPECT_EQ(c.call(calls::kSetVelocity, {"0.7900000000", "0"}).rc, grc::kOk);
  EXPECT_EQ(c.call(calls::kSetVelocity, {"0.8000000000", "0"}).rc, grc::kIvParam);
  EXPECT_EQ(c.call(calls::kStopController, {"1"}).rc, grc::kOk);
  EXPECT_EQ(c.call(calls::kMakePositioning, {"6.3", "1.0", "0", "0", "0"}).rc, grc::kIvParam);
  EXPECT_EQ(c.call(calls::kSetEdmMode, {"99"}).rc, grc::kIvParam);
  EXPECT_EQ(c.call({"NoSuchCall", 4242, 1000}).rc, grc::kComProcUnavail);
}

TEST(EmuClient, SeedMakesTheNoiseRepeatable) {
  auto readings = [](const std::string& seed) {
    StationEmu emu({"--seed", seed});
    TotalStation ts(emu.port);
    std::vector<double> v;
    for (int i = 0; i < 5; ++i) v.push_back(ts.get_angle5().value.v);
    return v;
  };
  const auto a = readings("11"), b = readings("11"), c = readings("12");
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_NE(a[0], a[1]);  // the noise varies from reading to reading
}

TEST(EmuClient, BadEmulatorArgumentsAreOneLineErrors) {
  const std::string bad_scene = "/tmp/sg-station-bad-scene-" + std::to_string(::getpid()) + ".yaml";
  {
    std::FILE* f = std::fopen(bad_scene.c_str(), "w");
    std::fputs("%YAML:1.0\nmotors: { max_speed: -1.0 }\n", f);
    std::fclose(f);
  }
  sg::test::ChildProcess p({sg::test::bin_path("station-emu").string(), "--scene", bad_scene},
                           false);
  EXPECT_EQ(p.read_line(std::chrono::seconds(5)), "") << "no pty path on a bad scene";
  EXPECT_EQ(p.wait(), 1);
  ::unlink(bad_scene.c_str());
  sg::test::ChildProcess q({sg::test::bin_path("station-emu").string(), "--inject", "9027"});
  EXPECT_EQ(q.wait(), 2);
}

TEST(EmuClient, PacedLineStillAnswersAt19200Baud) {
  StationEmu emu({"--baud", "19200"});
  ClientOptions o;
  o.baud = 19200;
  TotalStation ts(emu.port, o);
  EXPECT_EQ(ts.instrument_name().value, "TS16");
  EXPECT_NEAR(ts.get_angle5().value.v, kPi / 2, kAngleTol);
}

}  // namespace
