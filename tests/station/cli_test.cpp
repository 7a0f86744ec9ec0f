// `stereograsp station` through the real binary against station-emu, with --json (before and
// after the subcommand), bad input, and instrument errors as one line and a non-zero status.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <numbers>

#include "station_emu_fixture.hpp"

namespace {

using sg::test::run_stereograsp;
using sg::test::StationEmu;
constexpr double kPi = std::numbers::pi;

nlohmann::json parse(const std::string& s) {
  return nlohmann::json::parse(s, nullptr, false);
}

TEST(EmuCli, InfoAndAnglesAsJson) {
  StationEmu emu;
  std::string out, err;
  ASSERT_EQ(run_stereograsp("station --port " + emu.port + " --json info", &out, &err), 0) << err;
  auto j = parse(out);
  ASSERT_FALSE(j.is_discarded()) << out;
  EXPECT_EQ(j["instrument"], "TS16");
  EXPECT_EQ(j["serial"], 3012345);
  EXPECT_EQ(j["software"], "7.20.1");
  EXPECT_EQ(j.size(), 3u);
  // --json after the subcommand.
  ASSERT_EQ(run_stereograsp("station --port " + emu.port + " angles --json", &out, &err), 0) << err;
  j = parse(out);
  ASSERT_FALSE(j.is_discarded()) << out;
  EXPECT_NEAR(j["v"].get<double>(), kPi / 2, 30e-6);
  EXPECT_EQ(j.size(), 2u);
}

TEST(EmuCli, PointWithUnitsAndMeasureWithAStationFile) {
  StationEmu emu;
  std::string out, err;
  ASSERT_EQ(
      run_stereograsp("station --port " + emu.port + " point 350gon 95deg --json", &out, &err), 0)
      << err;
  auto j = parse(out);
  EXPECT_NEAR(j["hz"].get<double>(), 350 * kPi / 200, 30e-6);
  EXPECT_NEAR(j["v"].get<double>(), 95 * kPi / 180, 30e-6);

  // At the target: centre (10, -2, -1.45) in the instrument frame.
  const double hz = std::atan2(-2.0, 10.0) + 2 * kPi;
  const double v = std::acos(-1.45 / std::sqrt(100 + 4 + 1.45 * 1.45));
  char cmd[200];
  std::snprintf(cmd, sizeof cmd, " point %.10f %.10frad", hz, v);
  ASSERT_EQ(run_stereograsp("station --port " + emu.port + cmd, &out, &err), 0) << err;
  const std::string station = "/tmp/sg-station-cli-" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(station) << "%YAML:1.0\nposition: [ 100.0, 200.0, 5.0 ]\nhz_orientation: 0\n";
  ASSERT_EQ(run_stereograsp("station --port " + emu.port + " --json measure --station " + station,
                            &out, &err),
            0)
      << err;
  ::unlink(station.c_str());
  j = parse(out);
  ASSERT_FALSE(j.is_discarded()) << out;
  for (const char* k : {"hz", "v", "slope_distance", "x", "y", "z"})
    EXPECT_TRUE(j.contains(k)) << k;
  const double s = j["slope_distance"].get<double>();
  EXPECT_NEAR(s, std::sqrt(104 + 1.45 * 1.45) * (1 - 0.01 / std::sqrt(104.0)), 0.006);
  // The front face of the target, seen from a station at (100, 200, 5).
  EXPECT_NEAR(j["x"].get<double>(), 100 + 10 * (1 - 0.01 / std::sqrt(104.0)), 0.01);
  EXPECT_NEAR(j["y"].get<double>(), 200 - 2 * (1 - 0.01 / std::sqrt(104.0)), 0.01);
  EXPECT_NEAR(j["z"].get<double>(), 5 - 1.45, 0.01);
}

TEST(EmuCli, MoveAndStop) {
  StationEmu emu;
  std::string out, err;
  ASSERT_EQ(
      run_stereograsp("station --port " + emu.port + " move --hz-speed 10deg/s --v-speed 0 --json",
                      &out, &err),
      0)
      << err;
  auto j = parse(out);
  EXPECT_NEAR(j["hz_speed"].get<double>(), 10 * kPi / 180, 1e-12);
  ASSERT_EQ(run_stereograsp("station --port " + emu.port + " stop --json", &out, &err), 0) << err;
  j = parse(out);
  EXPECT_GT(j["hz"].get<double>(), 0.0) << "turned clockwise before the stop";
  // A second stop: nothing is running, the instrument says so.
  EXPECT_EQ(run_stereograsp("station --port " + emu.port + " stop", &out, &err), 1);
  EXPECT_NE(err.find("MOT_StopController: MOT_UNREADY (1792)"), std::string::npos) << err;
}

TEST(EmuCli, InstrumentErrorIsOneLineAndNonZero) {
  StationEmu emu({"--inject", "9027:2"});
  std::string out, err;
  EXPECT_EQ(run_stereograsp("station --port " + emu.port + " point 1 1 --json", &out, &err), 1);
  EXPECT_TRUE(out.empty()) << out;
  EXPECT_EQ(err, "stereograsp station: AUT_MakePositioning: GRC_IVPARAM (2): invalid parameter\n");
}

TEST(EmuCli, WarningPrintsTheResultAndExitsThree) {
  StationEmu emu({"--inject", "2107:1284"});
  std::string out, err;
  EXPECT_EQ(run_stereograsp("station --port " + emu.port + " angles --json", &out, &err), 3);
  EXPECT_FALSE(parse(out).is_discarded()) << out;
  EXPECT_NE(err.find("warning: TMC_GetAngle5: TMC_ACCURACY_GUARANTEE (1284)"), std::string::npos)
      << err;
}

TEST(EmuCli, MeasureIntoTheSkyHasNoDistance) {
  StationEmu emu;
  std::string out, err;
  ASSERT_EQ(run_stereograsp("station --port " + emu.port + " point 100gon 80gon", &out, &err), 0);
  EXPECT_EQ(run_stereograsp("station --port " + emu.port + " measure --json", &out, &err), 1);
  EXPECT_NE(err.find("TMC_GetSimpleMea: TMC_ANGLE_OK (1285): angles valid, no distance"),
            std::string::npos)
      << err;
}

TEST(EmuCli, BadInputIsRefusedWithOneLine) {
  std::string out, err;
  // No port at all, a port that does not exist, a bad unit, an out-of-range speed or angle.
  EXPECT_EQ(run_stereograsp("station angles", &out, &err), 2);
  EXPECT_NE(err.find("--port is required"), std::string::npos) << err;
  EXPECT_EQ(run_stereograsp("station --port /dev/sg-none angles", &out, &err), 1);
  EXPECT_NE(err.find("/dev/sg-none: no such device"), std::string::npos) << err;
  EXPECT_EQ(run_stereograsp("station --port /dev/sg-none point 10furlong 1", &out, &err), 2);
  EXPECT_NE(err.find("HZ: unknown unit 'furlong'"), std::string::npos) << err;
  EXPECT_EQ(
      run_stereograsp("station --port /dev/sg-none move --hz-speed 1 --v-speed 0", &out, &err), 2);
  EXPECT_NE(err.find("MOT_SetVelocity: Hz speed 1 rad/s outside [-0.79, 0.79] rad/s, not sent"),
            std::string::npos)
      << err;
  EXPECT_EQ(run_stereograsp("station --port /dev/sg-none point -5deg 90deg", &out, &err), 2);
  EXPECT_NE(err.find("AUT_MakePositioning: Hz"), std::string::npos) << err;
  EXPECT_EQ(run_stereograsp("station --port /dev/sg-none measure --station /nonexistent.yaml", &out,
                            &err),
            2);
  EXPECT_NE(err.find("/nonexistent.yaml"), std::string::npos) << err;
  for (const std::string& e : {err}) EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;
}

TEST(EmuCli, SilentPortTimesOut) {
  // station-emu with NullProc... a pty nobody answers: the emulator's own, with the emulator
  // stopped (SIGSTOP), so the port exists but stays silent.
  StationEmu emu;
  emu.proc->signal(SIGSTOP);
  std::string out, err;
  EXPECT_EQ(run_stereograsp("station --port " + emu.port + " angles", &out, &err), 1);
  EXPECT_NE(err.find("TMC_GetAngle5: no reply from " + emu.port), std::string::npos) << err;
  emu.proc->signal(SIGCONT);
}

}  // namespace
