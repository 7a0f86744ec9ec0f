// The tracking loop's speed law on a simulated telescope (an integrator of the commanded speed,
// frames every 0.25 s, 50 ms from exposure to command): no overshoot on a step, the moving
// target followed with its speed fed forward, the speed bounded, a jump handed to positioning.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "track/pointing_controller.hpp"

namespace st = sg::track;

namespace {

struct SimRun {
  double max_pointing = -1e9, final_error = 0, max_speed = 0, max_error_late = 0;
  int positionings = 0;
};

SimRun simulate(const std::function<double(double)>& target, double seconds) {
  st::PointingController c;
  const double dt = 0.25, latency = 0.05;
  double p = 0, speed = 0, t = 0;
  SimRun r;
  while (t < seconds) {
    const double e = target(t) - p;  // exposure at t
    p += speed * latency;            // processing
    const st::SpeedCommand cmd = c.update(t, target(t), 0.0, e, 0.0, latency);
    if (cmd.position) {
      ++r.positionings;
      p = target(t);
      speed = 0;
    } else {
      speed = cmd.hz_speed;
    }
    r.max_speed = std::max(r.max_speed, std::abs(speed));
    p += speed * (dt - latency);
    t += dt;
    r.max_pointing = std::max(r.max_pointing, p);
    if (t > seconds - 2) r.max_error_late = std::max(r.max_error_late, std::abs(target(t) - p));
  }
  r.final_error = target(t) - p;
  return r;
}

}  // namespace

TEST(PointingController, StepIsApproachedWithoutOvershoot) {
  const SimRun r = simulate([](double t) { return t >= 1.0 ? 0.02 : 0.0; }, 8);
  EXPECT_LE(r.max_pointing, 0.02 * 1.001);
  EXPECT_LT(std::abs(r.final_error), 1e-4);
  EXPECT_EQ(r.positionings, 0);
}

TEST(PointingController, MovingTargetIsFollowedWithItsSpeedFedForward) {
  // 0.05 rad/s: 0.5 m/s at 10 m, starting from rest at t = 1 s.
  const SimRun r = simulate([](double t) { return t > 1.0 ? 0.05 * (t - 1.0) : 0.0; }, 8);
  EXPECT_LT(r.max_error_late, 1e-3);  // without the feed-forward: 0.05 * 0.4 = 20 mrad behind
  EXPECT_EQ(r.positionings, 0);
}

TEST(PointingController, SpeedIsBoundedAndJumpsArePositioned) {
  const SimRun fast = simulate([](double t) { return 0.9 * t; }, 3);
  EXPECT_LE(fast.max_speed, 0.5 + 1e-12);
  const SimRun jump = simulate([](double t) { return t >= 1.0 ? 0.2 : 0.0; }, 3);
  EXPECT_EQ(jump.positionings, 1);
  EXPECT_LT(std::abs(jump.final_error), 1e-9);
}
