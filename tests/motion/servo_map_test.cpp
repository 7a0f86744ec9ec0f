// Servo mapping and the servo output clock.
#include <gtest/gtest.h>

#include <cmath>

#include "../kinematics/arm_files.hpp"
#include "core/motion/joint_trajectory.hpp"
#include "core/servo_map.hpp"

namespace {

TEST(ServoMap, LinearWithDirectionZeroAndClamp) {
  armfw::JointConfig j;
  j.servo_center_us = 1500;
  j.servo_us_per_rad = 400;
  j.servo_zero = 0.1f;
  j.servo_min_us = 600;
  j.servo_max_us = 2400;
  EXPECT_FLOAT_EQ(armfw::joint_to_pulse(j, 0.1f), 1500);
  EXPECT_FLOAT_EQ(armfw::joint_to_pulse(j, 0.6f), 1700);
  j.direction = -1;
  EXPECT_FLOAT_EQ(armfw::joint_to_pulse(j, 0.6f), 1300);
  EXPECT_FLOAT_EQ(armfw::joint_to_pulse(j, 10.0f), 600);
  EXPECT_FLOAT_EQ(armfw::joint_to_pulse(j, -10.0f), 2400);
  EXPECT_FLOAT_EQ(armfw::joint_to_pulse(j, NAN), 600);
  for (float q = -2.0f; q <= 2.0f; q += 0.125f)
    EXPECT_NEAR(armfw::pulse_to_joint(j, armfw::joint_to_pulse(j, q)), q, 1e-5) << q;
}

TEST(ServoMap, DesktopArmLimitsStayInsideTheServoRange) {
  const armfw::ArmConfig c = sg::test::shipped_arm("desktop6");
  for (int i = 0; i < armfw::kMaxJoints; ++i) {
    const armfw::JointConfig& j = c.joints[i];
    for (float q : {j.q_min, j.q_max}) {
      const float p = armfw::joint_to_pulse(j, q);
      EXPECT_GT(p, j.servo_min_us) << "joint " << i << " limit reaches the clamp";
      EXPECT_LT(p, j.servo_max_us) << "joint " << i << " limit reaches the clamp";
    }
  }
  float pulses[armfw::kServoChannels];
  const float q[armfw::kMaxJoints] = {0.5f, -0.5f, 0.5f, 0, 0, 0};
  armfw::map_servos(c, q, true, pulses);
  EXPECT_FLOAT_EQ(pulses[6], c.gripper_closed_us);
  EXPECT_GT(pulses[0], 1500);
  EXPECT_LT(pulses[2], 1500);  // joint 3 turns the other way
  armfw::map_servos(c, q, false, pulses);
  EXPECT_FLOAT_EQ(pulses[6], c.gripper_open_us);
}

TEST(ServoClock, EvenFramesAtEveryRate) {
  for (uint16_t hz : {50, 60, 100, 200, 250, 300, 333}) {
    armfw::ServoClock clk(hz);
    int frames = 0, last = -1, max_gap = 0, min_gap = 1000;
    for (int t = 0; t < 10000; ++t) {
      if (!clk.tick()) continue;
      if (last >= 0) {
        max_gap = std::max(max_gap, t - last);
        min_gap = std::min(min_gap, t - last);
      }
      last = t;
      ++frames;
    }
    EXPECT_EQ(frames, hz * 10) << hz;
    EXPECT_LE(max_gap, static_cast<int>(std::ceil(1000.0 / hz))) << hz;
    EXPECT_GE(min_gap, static_cast<int>(std::floor(1000.0 / hz))) << hz;
  }
  armfw::ServoClock clk(1000);
  EXPECT_EQ(clk.rate(), 333);
  clk.set_rate(10);
  EXPECT_EQ(clk.rate(), 50);
  EXPECT_TRUE(clk.tick());  // first frame right away
}

// The servo stream sampled from a 1 kHz trajectory follows it: each frame's pulse is the
// mapping of the trajectory at that tick.
TEST(ServoClock, SamplesTheInterpolation) {
  const armfw::ArmConfig c = sg::test::shipped_arm("desktop6");
  armfw::JointTrajectory<float> tr;
  armfw::JointLimits<float> lim[armfw::kMaxJoints];
  for (int i = 0; i < armfw::kMaxJoints; ++i)
    lim[i] = {c.joints[i].v_max, c.joints[i].a_max, c.joints[i].j_max};
  const float q0[armfw::kMaxJoints] = {}, q1[armfw::kMaxJoints] = {1, -1, 0.5f, 0.2f, -0.3f, 2};
  ASSERT_TRUE(tr.plan(armfw::kMaxJoints, q0, nullptr, nullptr, q1, lim));
  armfw::ServoClock clk(c.servo_rate_hz);
  float prev[armfw::kServoChannels] = {};
  int frames = 0;
  const int ticks = static_cast<int>(tr.duration() * 1000) + 1000 / c.servo_rate_hz + 1;
  for (int t = 0; t <= ticks; ++t) {
    float q[armfw::kMaxJoints];
    tr.sample(t * 1e-3f, q, nullptr, nullptr);
    if (!clk.tick()) continue;
    float p[armfw::kServoChannels];
    armfw::map_servos(c, q, false, p);
    if (frames > 0) {
      for (int i = 0; i < armfw::kMaxJoints; ++i) {
        // Between frames a joint moves at most v_max * frame period.
        const float max_step =
            c.joints[i].servo_us_per_rad * c.joints[i].v_max * (1.0f / c.servo_rate_hz + 1e-3f);
        EXPECT_LE(std::fabs(p[i] - prev[i]), max_step * 1.0001f);
      }
    }
    std::copy(p, p + armfw::kServoChannels, prev);
    ++frames;
  }
  EXPECT_NEAR(frames, ticks * 1e-3 * c.servo_rate_hz, 1.5);
  for (int i = 0; i < armfw::kMaxJoints; ++i)
    EXPECT_NEAR(prev[i], armfw::joint_to_pulse(c.joints[i], q1[i]), 1e-3);
}

}  // namespace
