// A new joint move blended onto a running one never passes the joint's v_max, whatever the
// start's acceleration and the new speed_scale (found by the protocol model test: a start at
// a0 = -8 rad/s^2 replanned at speed_scale 0.25 swung to 27 rad/s within the jerk limit).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/motion/joint_trajectory.hpp"

namespace {

struct Case {
  float v0, a0, q1, scale;
};

TEST(JointBlend, VelocityStaysWithinVMaxFromAnAcceleratingStart) {
  const Case cases[] = {{1.9f, 5.0f, 2.0f, 1.0f},     {0.056f, -8.0f, -0.42f, 0.246f},
                        {-1.95f, -8.0f, -2.0f, 0.3f}, {1.99f, 8.0f, 0.1f, 1.0f},
                        {0.5f, 8.0f, -1.0f, 0.05f},   {-0.2f, 7.0f, 1.5f, 0.6f},
                        {2.0f, 0.0f, 0.5f, 0.1f}};
  for (const Case& c : cases) {
    armfw::JointLimits<float> lim[1] = {{2.0f, 8.0f, 80.0f}};
    const float q0[1] = {0}, v0[1] = {c.v0}, a0[1] = {c.a0}, q1[1] = {c.q1};
    armfw::JointTrajectory<float> tr;
    ASSERT_TRUE(tr.plan(1, q0, v0, a0, q1, lim, c.scale));
    float vmax = 0, q = 0, v = 0, a = 0, qprev = 0, step = 0;
    for (float t = 0.001f; t < tr.duration() + 0.002f; t += 0.001f) {
      tr.sample(t, &q, &v, &a);
      vmax = std::fmax(vmax, std::fabs(v));
      step = std::fmax(step, std::fabs(q - qprev));
      qprev = q;
    }
    EXPECT_LE(vmax, 2.0f * 1.0005f) << "v0 " << c.v0 << " a0 " << c.a0 << " scale " << c.scale;
    EXPECT_LE(step, 2.0f * 0.001f * 1.0005f);
    EXPECT_NEAR(q, c.q1, 1e-4f) << "arrives";
    EXPECT_LT(tr.duration(), 30.0f)
        << "no pathological stretch: v0 " << c.v0 << " a0 " << c.a0 << " scale " << c.scale;
  }
}

}  // namespace

namespace {

// The extent the core checks against the joint limits before it accepts a blended move (a
// start with speed or acceleration can carry a joint past its target, or back past its start)
// is the path's true extent: compared with the densely sampled path over random starts.
TEST(JointBlend, ExtentIsTheSampledPathsExtent) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int overshoots = 0;
  for (int k = 0; k < 400; ++k) {
    armfw::JointLimits<float> lim[2] = {{2.0f, 8.0f, 80.0f}, {0.6f, 12.0f, 120.0f}};
    const float q0[2] = {2.0f * u(rng), u(rng)}, v0[2] = {2.0f * u(rng), 0.5f * u(rng)};
    const float a0[2] = {8.0f * u(rng), 0}, q1[2] = {2.0f * u(rng), u(rng)};
    const float scale = k % 3 == 0 ? 1.0f : 0.2f + 0.8f * std::fabs(u(rng));
    armfw::JointTrajectory<float> tr;
    ASSERT_TRUE(tr.plan(2, q0, v0, a0, q1, lim, scale));
    float lo = 0, hi = 0;
    tr.extent(0, &lo, &hi);
    float slo = q0[0], shi = q0[0], q[2];
    for (float t = 0; t < tr.duration() + 0.001f; t += 0.0005f) {
      tr.sample(t, q, nullptr, nullptr);
      slo = std::fmin(slo, q[0]);
      shi = std::fmax(shi, q[0]);
    }
    EXPECT_NEAR(lo, slo, 2e-4f) << "start " << k;
    EXPECT_NEAR(hi, shi, 2e-4f) << "start " << k;
    if (shi > std::fmax(q0[0], q1[0]) + 0.01f || slo < std::fmin(q0[0], q1[0]) - 0.01f)
      ++overshoots;
  }
  EXPECT_GT(overshoots, 20) << "the starts include paths that leave [start, target]";
}

// The state the protocol model test found: joint 1 just below its +2.3 limit, moving down
// slowly but accelerating upward hard (the tail of a move that had reversed). A move down from
// there rises to 2.312 before it comes back; the firmware's check must see it.
TEST(JointBlend, ExtentSeesTheRiseBeforeTheReturn) {
  armfw::JointLimits<float> lim[1] = {{1.62f, 8.0f, 80.0f}};
  const float q0[1] = {2.2887f}, v0[1] = {-0.1604f}, a0[1] = {8.0f}, q1[1] = {0.0535f};
  armfw::JointTrajectory<float> tr;
  ASSERT_TRUE(tr.plan(1, q0, v0, a0, q1, lim, 1.0f));
  float lo, hi;
  tr.extent(0, &lo, &hi);
  EXPECT_GT(hi, 2.3f + 1e-3f);
  EXPECT_NEAR(lo, 0.0535f, 1e-4f);
}

}  // namespace
