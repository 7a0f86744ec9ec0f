// The distance step of the tracking loop (RangeReducer): readings taken while the telescope
// follows a target along a rail, a few milliseconds before the frame's exposure and with the
// line of sight beside the tracked point, reduce to the tracked point's range at the exposure.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "station/polar.hpp"
#include "track/range_reduction.hpp"

namespace {

using sg::track::Face;
using sg::track::RangeOptions;
using sg::track::RangeReading;
using sg::track::RangeReducer;

// The emulator's rail: the face's centre 1 cm in front of (10, y, -1.45) m, the face plumb and
// turned to the instrument; the trolley at 0.5 m/s from y = -2 m.
struct Rail {
  double speed = 0.5;
  Eigen::Vector3d centre(double t) const {
    const Eigen::Vector3d c(10.0, -2.0 + speed * t, -1.45);
    const Eigen::Vector3d h(c.x(), c.y(), 0.0);
    return c - 0.01 * h.normalized();
  }
  // The range along the line of sight (hz, v) to the face at time t.
  double range(double hz, double v, double t) const {
    const Eigen::Vector3d c = centre(t);
    const Eigen::Vector3d n = -Eigen::Vector3d(c.x(), c.y(), 0.0).normalized();
    const Eigen::Vector3d l = sg::station::line_of_sight(hz, v);
    return n.dot(c) / n.dot(l);
  }
};

// The telescope's angles at time t: on the face's centre, less the offset (dhz, dv).
void telescope(const Rail& rail, double t, double dhz, double dv, double& hz, double& v) {
  const auto p = sg::station::local_to_polar(rail.centre(t));
  hz = p.hz - dhz;
  v = p.v - dv;
}

// Feeds the track's points at 30 Hz up to (not including) t_end.
void feed(RangeReducer& red, const Rail& rail, double t_end) {
  for (double t = t_end - 2.0; t < t_end - 1e-9; t += 1.0 / 30) {
    const auto p = sg::station::local_to_polar(rail.centre(t));
    red.add_point(t, p.hz, p.v, p.s);
  }
}

TEST(RangeReduction, ReadingsBeforeTheExposureAndBesideThePointGiveItsRange) {
  const Rail rail;
  const double dhz = 0.0008, dv = 4e-4;  // ~2 px and ~1 px from the crosshair
  // In the middle of the rail (y = -0.15 m) and near its end (y = -1.8 m: the range changes
  // by 9 cm/s there).
  for (const double t_exp : {3.7, 0.4}) {
    RangeReducer red;
    feed(red, rail, t_exp);
    std::vector<RangeReading> readings;
    for (int k = 4; k >= 1; --k) {  // every 3 ms, the last 3 ms before the exposure
      const double t = t_exp - 0.003 * k;
      double hz = 0, v = 0;
      telescope(rail, t, dhz, dv, hz, v);
      readings.push_back({hz, v, rail.range(hz, v, t)});
    }
    double hz_e = 0, v_e = 0;
    telescope(rail, t_exp, dhz, dv, hz_e, v_e);
    const double truth = rail.centre(t_exp).norm();
    const auto r = red.reduce(readings, hz_e, v_e, t_exp, dhz, dv);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->used, 4);
    EXPECT_NEAR(r->s, truth, 20e-6) << "t " << t_exp;
    // As read, the same readings are off by the motion and the offset on the oblique face
    // (0.6 mm in the middle of the rail; near its end the two happen to cancel).
    double mean = 0;
    for (const RangeReading& k : readings) mean += k.s / 4;
    if (t_exp > 1) {
      EXPECT_GT(std::abs(mean - truth), 0.4e-3);
    }
  }
}

TEST(RangeReduction, PlumbFaceOffsetInVIsCorrectedSquareFaceIsNot) {
  // A still target, the line of sight 2 px (0.86 mrad) above the tracked point.
  const Rail rail{0.0};
  const double dv = 8.6e-4;
  double hz = 0, v = 0;
  telescope(rail, 0, 0, dv, hz, v);
  const std::vector<RangeReading> readings(3, RangeReading{hz, v, rail.range(hz, v, 0)});
  const double truth = rail.centre(0).norm();
  RangeOptions plumb, any;
  any.face = Face::any;
  RangeReducer a(plumb), b(any);
  EXPECT_NEAR(a.reduce(readings, hz, v, 0, 0, dv)->s, truth, 5e-6);
  EXPECT_GT(std::abs(b.reduce(readings, hz, v, 0, 0, dv)->s - truth), 1e-3);  // 1.2 mm
}

TEST(RangeReduction, StandstillAveragesAndDropsTheOffFaceReading) {
  const Rail rail{0.0};
  RangeReducer red;
  feed(red, rail, 5.0);
  double hz = 0, v = 0;
  telescope(rail, 5.0, 0, 0, hz, v);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 1e-3);
  const double truth = rail.centre(5.0).norm();
  double err2 = 0;
  const int trials = 400;
  for (int i = 0; i < trials; ++i) {
    std::vector<RangeReading> readings;
    for (int k = 0; k < 4; ++k) readings.push_back({hz, v, truth + noise(rng)});
    readings.push_back({hz, v, truth + 1.2});  // the laser on the ground behind
    const auto r = red.reduce(readings, hz, v, 5.0);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->used, 4);
    EXPECT_EQ(r->dropped, 1);
    EXPECT_NEAR(r->slope, 0.0, 1e-9);
    err2 += (r->s - truth) * (r->s - truth);
  }
  EXPECT_NEAR(std::sqrt(err2 / trials), 0.5e-3, 0.05e-3);  // 1 mm / sqrt(4)
}

TEST(RangeReduction, ReadingsFromLongBeforeTheExposureAreDropped) {
  // The loop stalled 0.2 s between the readings and the exposure: the telescope turned
  // 10 mrad with the trolley, and the reduction would rest on the slope alone.
  const Rail rail;
  RangeReducer red;
  feed(red, rail, 2.0);
  double hz = 0, v = 0, hz_e = 0, v_e = 0;
  telescope(rail, 1.8, 0, 0, hz, v);
  telescope(rail, 2.0, 0, 0, hz_e, v_e);
  const std::vector<RangeReading> readings(4, RangeReading{hz, v, rail.range(hz, v, 1.8)});
  EXPECT_FALSE(red.reduce(readings, hz_e, v_e, 2.0));
}

TEST(RangeReduction, TooFewAgreeingReadingsGiveNoRange) {
  RangeOptions o;
  o.min_readings = 3;
  RangeReducer red(o);
  EXPECT_FALSE(red.reduce({}, 0, 1.7, 0));
  EXPECT_FALSE(red.reduce({{0, 1.7, 10.0}, {0, 1.7, 10.0}}, 0, 1.7, 0));
  EXPECT_FALSE(red.reduce({{0, 1.7, 10.0}, {0, 1.7, 10.5}, {0, 1.7, 11.0}}, 0, 1.7, 0));
  EXPECT_TRUE(red.reduce({{0, 1.7, 10.0}, {0, 1.7, 10.001}, {0, 1.7, 10.002}}, 0, 1.7, 0));
}

}  // namespace
