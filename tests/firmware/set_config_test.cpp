// Issue 13, fault 2: a configuration change never moves an output. Refused (with a reason)
// while the arm moves or when the current position lies outside the new limits; accepted
// otherwise, and then the commanded position and the servo pulses stay exactly where they were.
#include <gtest/gtest.h>

#include "core/config_wire.hpp"
#include "firmware_rig.hpp"

namespace {

using sg::fwtest::is_ack;
using sg::fwtest::is_nack;
using sg::fwtest::move_joints;
using sg::fwtest::Rig;
using sg::fwtest::simple;

armlink_Command set_config(const armfw::ArmConfig& c) {
  armlink_Command cmd = simple(armlink_Command_set_config_tag);
  cmd.body.set_config.has_config = true;
  armfw::config_to_wire(c, &cmd.body.set_config.config);
  return cmd;
}

// Moves joint 2 to 1.5 rad and waits until the arm is at rest there.
void park(Rig& rig) {
  ASSERT_TRUE(rig.hello(3));
  ASSERT_TRUE(is_ack(rig.command(move_joints({0, 1.5f, 0, 0, 0, 0}))));
  ASSERT_TRUE(rig.run_until(
      [](const armfw::Arm& a) { return a.state() == armlink_ArmState_STATE_IDLE; }, 10000));
}

TEST(SetConfig, LimitsExcludingThePositionAreRefusedAndNothingMoves) {
  Rig rig;
  park(rig);
  rig.ticks(40);  // a servo frame at the parked position
  float pulses[armfw::kServoChannels];
  std::copy(rig.hal.pulses, rig.hal.pulses + armfw::kServoChannels, pulses);
  armfw::ArmConfig c = rig.arm().config();
  c.joints[1].q_max = 1.0f;
  const armlink_Reply r = rig.command(set_config(c));
  ASSERT_TRUE(is_nack(r, armlink_NackReason_NACK_OUT_OF_LIMITS)) << r.body.nack.detail;
  EXPECT_NE(std::string(r.body.nack.detail).find("q2"), std::string::npos) << r.body.nack.detail;
  rig.ticks(100);
  EXPECT_FLOAT_EQ(rig.arm().q_cmd()[1], 1.5f);
  EXPECT_FLOAT_EQ(rig.arm().config().joints[1].q_max, 2.3f) << "refused, so not applied";
  for (int i = 0; i < armfw::kServoChannels; ++i) EXPECT_FLOAT_EQ(rig.hal.pulses[i], pulses[i]);
  EXPECT_EQ(rig.arm().state(), armlink_ArmState_STATE_IDLE);
}

TEST(SetConfig, LimitsThatKeepThePositionAreAppliedWithoutAJump) {
  Rig rig;
  park(rig);
  rig.ticks(40);
  float pulses[armfw::kServoChannels];
  std::copy(rig.hal.pulses, rig.hal.pulses + armfw::kServoChannels, pulses);
  armfw::ArmConfig c = rig.arm().config();
  c.joints[1].q_max = 1.6f;
  c.joints[0].v_max = 1.0f;
  ASSERT_TRUE(is_ack(rig.command(set_config(c))));
  rig.ticks(100);
  EXPECT_FLOAT_EQ(rig.arm().config().joints[1].q_max, 1.6f);
  EXPECT_FLOAT_EQ(rig.arm().q_cmd()[1], 1.5f);
  for (int i = 0; i < armfw::kServoChannels; ++i) EXPECT_FLOAT_EQ(rig.hal.pulses[i], pulses[i]);
}

TEST(SetConfig, RefusedWhileMovingOrStopping) {
  Rig rig;
  ASSERT_TRUE(rig.hello(3));
  ASSERT_TRUE(is_ack(rig.command(move_joints({0, 1.5f, 0, 0, 0, 0}))));
  rig.ticks(50);
  const armfw::ArmConfig c = rig.arm().config();
  EXPECT_TRUE(is_nack(rig.command(set_config(c)), armlink_NackReason_NACK_BUSY));
  ASSERT_TRUE(is_ack(rig.command(simple(armlink_Command_stop_tag))));
  EXPECT_EQ(rig.arm().state(), armlink_ArmState_STATE_STOPPING);
  EXPECT_TRUE(is_nack(rig.command(set_config(c)), armlink_NackReason_NACK_BUSY));
}

TEST(SetConfig, RefusedOutsideTheLimitsInEStopToo) {
  // An e-stopped arm holds its outputs; a configuration that would clamp them is refused too.
  Rig rig;
  ASSERT_TRUE(rig.hello(3));
  ASSERT_TRUE(is_ack(rig.command(move_joints({0, 0, 0, 0, 0, -1.2f}))));
  ASSERT_TRUE(rig.run_until(
      [](const armfw::Arm& a) { return a.state() == armlink_ArmState_STATE_IDLE; }, 10000));
  ASSERT_TRUE(is_ack(rig.command(simple(armlink_Command_estop_tag))));
  armfw::ArmConfig c = rig.arm().config();
  c.joints[5].q_min = -1.0f;
  EXPECT_TRUE(is_nack(rig.command(set_config(c)), armlink_NackReason_NACK_OUT_OF_LIMITS));
  rig.ticks(20);
  EXPECT_FLOAT_EQ(rig.arm().q_cmd()[5], -1.2f);
}

}  // namespace
