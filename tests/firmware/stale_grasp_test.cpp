// Issue 13, fault 1: an active grasp sequence ends with every stop, fault, watchdog stop and
// new motion command; the next move is the one the host asked for, not the old grasp.
#include <gtest/gtest.h>

#include "firmware_rig.hpp"

namespace {

using sg::fwtest::grasp;
using sg::fwtest::is_ack;
using sg::fwtest::move_joints;
using sg::fwtest::Rig;
using sg::fwtest::simple;

bool grasp_phase(armlink_MotionPhase p) {
  return p == armlink_MotionPhase_PHASE_TO_PREGRASP || p == armlink_MotionPhase_PHASE_APPROACH ||
         p == armlink_MotionPhase_PHASE_GRIP || p == armlink_MotionPhase_PHASE_RETREAT ||
         p == armlink_MotionPhase_PHASE_TO_PLACE || p == armlink_MotionPhase_PHASE_RELEASE;
}

// Starts a grasp and lets it run into its approach line.
void start_grasp(Rig& rig) {
  ASSERT_TRUE(rig.hello(7));
  ASSERT_TRUE(is_ack(rig.command(grasp())));
  ASSERT_TRUE(rig.run_until(
      [](const armfw::Arm& a) { return a.phase() == armlink_MotionPhase_PHASE_APPROACH; }, 20000));
}

// After the interruption, a MoveJoints to `goal` must be what the arm does: a joint move that
// arrives at the goal with the gripper untouched, and no grasp phase ever reported again.
void expect_new_move_wins(Rig& rig) {
  const bool gripper_before = rig.arm().gripper_closed();
  const float goal[6] = {0.4f, -0.3f, 0.5f, 0.2f, -0.4f, 0.3f};
  ASSERT_TRUE(
      is_ack(rig.command(move_joints({goal[0], goal[1], goal[2], goal[3], goal[4], goal[5]}))));
  for (int t = 0; t < 20000 && rig.arm().state() == armlink_ArmState_STATE_MOVING; ++t) {
    ASSERT_FALSE(grasp_phase(rig.arm().phase()))
        << "stale grasp phase " << rig.arm().phase() << " at tick " << t;
    rig.ticks(1);
  }
  EXPECT_EQ(rig.arm().state(), armlink_ArmState_STATE_IDLE);
  EXPECT_EQ(rig.arm().phase(), armlink_MotionPhase_PHASE_DONE);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(rig.arm().q_cmd()[i], goal[i], 1e-4) << "joint " << i;
  EXPECT_EQ(rig.arm().gripper_closed(), gripper_before) << "the old grasp moved the gripper";
}

TEST(StaleGrasp, WatchdogStopEndsTheGrasp) {
  Rig rig;
  start_grasp(rig);
  // The host falls silent: the watchdog stops the arm.
  ASSERT_TRUE(
      rig.run_until([](const armfw::Arm& a) { return a.state() == armlink_ArmState_STATE_STOPPED; },
                    3000, false));
  EXPECT_EQ(rig.arm().fault(), armlink_FaultCode_FAULT_HOST_TIMEOUT);
  EXPECT_FALSE(grasp_phase(rig.arm().phase()));
  // The host comes back with a new session and asks for a joint move.
  ASSERT_TRUE(rig.hello(8));
  expect_new_move_wins(rig);
}

TEST(StaleGrasp, StopEndsTheGrasp) {
  Rig rig;
  start_grasp(rig);
  ASSERT_TRUE(is_ack(rig.command(simple(armlink_Command_stop_tag))));
  EXPECT_FALSE(grasp_phase(rig.arm().phase())) << "a stopping arm is in no grasp phase";
  ASSERT_TRUE(rig.run_until(
      [](const armfw::Arm& a) { return a.state() == armlink_ArmState_STATE_STOPPED; }, 3000));
  expect_new_move_wins(rig);
}

TEST(StaleGrasp, EStopThenResetEndsTheGrasp) {
  Rig rig;
  start_grasp(rig);
  ASSERT_TRUE(is_ack(rig.command(simple(armlink_Command_estop_tag))));
  ASSERT_TRUE(is_ack(rig.command(simple(armlink_Command_reset_tag))));
  expect_new_move_wins(rig);
}

TEST(StaleGrasp, NewMoveJointsSupersedesTheGrasp) {
  Rig rig;
  start_grasp(rig);
  expect_new_move_wins(rig);
}

TEST(StaleGrasp, HomeSupersedesTheGrasp) {
  Rig rig;
  start_grasp(rig);
  ASSERT_TRUE(is_ack(rig.command(simple(armlink_Command_home_tag))));
  for (int t = 0; t < 20000 && rig.arm().state() == armlink_ArmState_STATE_MOVING; ++t) {
    ASSERT_FALSE(grasp_phase(rig.arm().phase())) << "tick " << t;
    rig.ticks(1);
  }
  EXPECT_EQ(rig.arm().state(), armlink_ArmState_STATE_IDLE);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(rig.arm().q_cmd()[i], 0.0f, 1e-4) << "joint " << i;
}

}  // namespace
