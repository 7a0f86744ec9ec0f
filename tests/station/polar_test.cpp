// Polar to Cartesian (eqs. 9-11) against values computed by hand, the station's pose, and the
// station file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include "station/polar.hpp"
#include "station/station_pose.hpp"

namespace {

using namespace sg::station;
constexpr double kPi = std::numbers::pi;

void expect_point(const Eigen::Vector3d& p, double x, double y, double z) {
  EXPECT_NEAR(p.x(), x, 1e-9);
  EXPECT_NEAR(p.y(), y, 1e-9);
  EXPECT_NEAR(p.z(), z, 1e-9);
}

TEST(Polar, HandComputedPoints) {
  // Level, towards Hz = 0: along x.
  expect_point(polar_to_local(0, kPi / 2, 10), 10, 0, 0);
  // Hz = 100 gon (clockwise from x): along y.
  expect_point(polar_to_local(kPi / 2, kPi / 2, 5), 0, 5, 0);
  // Hz = 50 gon, V = 60 deg, s = 2: x = y = 2 * 0.70710678 * 0.86602540 = 1.22474487,
  // z = 2 * 0.5 = 1.
  expect_point(polar_to_local(kPi / 4, kPi / 3, 2), 1.2247448713915890, 1.2247448713915890, 1.0);
  // Hz = 300 gon, V = 120 deg (below the horizon), s = 4: x = 0, y = -4 * 0.8660254 = -3.4641016,
  // z = 4 * -0.5 = -2.
  expect_point(polar_to_local(3 * kPi / 2, 2 * kPi / 3, 4), 0, -3.4641016151377544, -2.0);
  // The zenith.
  expect_point(polar_to_local(1.234, 0, 7), 0, 0, 7);
}

TEST(Polar, StationPositionAndOrientation) {
  // Station at (100, 200, 10) whose Hz = 0 points to site azimuth 100 gon (the site's +y).
  const StationPose pose = levelled_station({100, 200, 10}, kPi / 2);
  expect_point(polar_to_world(pose, 0, kPi / 2, 10), 100, 210, 10);
  // Hz = 100 gon on the instrument is azimuth 200 gon in the site: towards -x.
  expect_point(polar_to_world(pose, kPi / 2, kPi / 2, 3), 97, 200, 10);
  // A tilted instrument (quaternion): 90 deg about the site's x axis maps local y to z.
  StationPose tilted;
  tilted.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()));
  expect_point(polar_to_world(tilted, kPi / 2, kPi / 2, 2), 0, 0, 2);
}

TEST(Polar, InverseRoundTrip) {
  for (double hz : {0.0, 0.3, 2.0, 4.0, 6.2}) {
    for (double v : {0.2, 1.0, kPi / 2, 2.5}) {
      const Polar p = local_to_polar(polar_to_local(hz, v, 12.5));
      EXPECT_NEAR(p.hz, hz, 1e-12);
      EXPECT_NEAR(p.v, v, 1e-12);
      EXPECT_NEAR(p.s, 12.5, 1e-12);
    }
  }
}

std::string write_temp(const std::string& text) {
  const std::string path =
      "/tmp/sg-station-pose-" + std::to_string(::getpid()) + "-" + std::to_string(rand()) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

TEST(StationPoseFile, ReadsPositionAndOrientation) {
  const std::string a =
      write_temp("%YAML:1.0\nposition: [ 1.5, -2.0, 3.25 ]\nhz_orientation: 1.0\n");
  const StationPose p = load_station_pose(a);
  EXPECT_DOUBLE_EQ(p.position.x(), 1.5);
  EXPECT_DOUBLE_EQ(p.position.z(), 3.25);
  EXPECT_NEAR(Eigen::AngleAxisd(p.rotation).angle(), 1.0, 1e-12);
  const std::string b = write_temp("%YAML:1.0\nposition: [ 0, 0, 0 ]\nrotation: [ 0, 0, 0, 1 ]\n");
  EXPECT_NEAR(load_station_pose(b).rotation.z(), 1.0, 1e-12);
  ::unlink(a.c_str());
  ::unlink(b.c_str());
}

TEST(StationPoseFile, BadFilesNameFileAndKey) {
  auto message = [](const std::string& text) {
    const std::string f = write_temp(text);
    std::string what;
    try {
      load_station_pose(f);
    } catch (const std::runtime_error& e) {
      what = e.what();
    }
    ::unlink(f.c_str());
    return what;
  };
  EXPECT_NE(message("%YAML:1.0\nhz_orientation: 1.0\n").find("'position'"), std::string::npos);
  EXPECT_NE(message("%YAML:1.0\nposition: [ 1, 2 ]\n").find("3 numbers"), std::string::npos);
  EXPECT_NE(message("%YAML:1.0\nposition: [ 1, 2, 3 ]\nrotation: [ 1, 1, 0, 0 ]\n").find("unit"),
            std::string::npos);
  EXPECT_NE(message("%YAML:1.0\nposition: [ 1, 2, 3 ]\nrotation: [ 1, 0, 0, 0 ]\n"
                    "hz_orientation: 0.1\n")
                .find("not both"),
            std::string::npos);
  EXPECT_THROW(load_station_pose("/nonexistent/station.yaml"), std::runtime_error);
}

}  // namespace
