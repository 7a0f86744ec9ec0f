// A new joint move blended onto a running one never passes the joint's v_max, whatever the
// start's acceleration and the new speed_scale (found by the protocol model test: a start at
// a0 = -8 rad/s^2 replanned at speed_scale 0.25 swung to 27 rad/s within the jerk limit).
#include <gtest/gtest.h>

#include <cmath>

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
