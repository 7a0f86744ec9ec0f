// Issue 13, fault 3: every numeric field of every command is range-checked before anything
// moves; the refusal names the field, and a refused command changes nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/config_wire.hpp"
#include "firmware_rig.hpp"

namespace {

using sg::fwtest::grasp;
using sg::fwtest::is_ack;
using sg::fwtest::is_nack;
using sg::fwtest::move_joints;
using sg::fwtest::Rig;
using sg::fwtest::simple;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// The command is refused with `why`, the detail names `field`, and the arm does not move.
void expect_refused(const armlink_Command& c, armlink_NackReason why, const char* field) {
  Rig rig;
  ASSERT_TRUE(rig.hello(5));
  float q0[6];
  std::copy(rig.arm().q_cmd(), rig.arm().q_cmd() + 6, q0);
  const armlink_Reply r = rig.command(c);
  ASSERT_EQ(r.which_body, armlink_Reply_nack_tag) << "accepted: " << field;
  EXPECT_EQ(r.body.nack.reason, why) << r.body.nack.detail;
  EXPECT_NE(std::string(r.body.nack.detail).find(field), std::string::npos)
      << "detail '" << r.body.nack.detail << "' does not name " << field;
  rig.ticks(200);
  EXPECT_EQ(rig.arm().state(), armlink_ArmState_STATE_IDLE);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(rig.arm().q_cmd()[i], q0[i]) << "joint " << i << " moved";
}

TEST(FieldRanges, MoveJointsSpeedScale) {
  for (float s : {-0.5f, kNaN, 1.5f, kInf, -kInf, 1.0001f})
    expect_refused(move_joints({0.5f, 0, 0, 0, 0, 0}, s), armlink_NackReason_NACK_MALFORMED,
                   "speed_scale");
}

TEST(FieldRanges, MoveJointsSpeedScaleInRangeIsObeyed) {
  // 0.25 of the limits: the move takes longer than at full speed (the scale is applied).
  auto duration = [](float s) {
    Rig rig;
    EXPECT_TRUE(rig.hello(5));
    EXPECT_TRUE(is_ack(rig.command(move_joints({1.0f, 0, 0, 0, 0, 0}, s))));
    int t = 0;
    while (rig.arm().state() == armlink_ArmState_STATE_MOVING && t < 60000) rig.ticks(1), ++t;
    return t;
  };
  const int full = duration(0), quarter = duration(0.25f);
  EXPECT_GT(quarter, 3 * full);
}

TEST(FieldRanges, MoveJointsPositions) {
  expect_refused(move_joints({0, 0, kNaN, 0, 0, 0}), armlink_NackReason_NACK_MALFORMED, "q3");
  expect_refused(move_joints({0, 0, 0, 0, 3.0f, 0}), armlink_NackReason_NACK_OUT_OF_LIMITS, "q5");
  expect_refused(move_joints({0, 0, 0, 0, 0}), armlink_NackReason_NACK_MALFORMED, "joint values");
}

TEST(FieldRanges, MoveToPoseFields) {
  armlink_Command c = grasp();
  c.body.move_to_pose.speed_scale = -1;
  expect_refused(c, armlink_NackReason_NACK_MALFORMED, "speed_scale");
  c = grasp();
  c.body.move_to_pose.speed_scale = kNaN;
  expect_refused(c, armlink_NackReason_NACK_MALFORMED, "speed_scale");
  c = grasp();
  c.body.move_to_pose.speed_scale = 2;
  expect_refused(c, armlink_NackReason_NACK_MALFORMED, "speed_scale");
  c = grasp();
  c.body.move_to_pose.approach = kNaN;
  expect_refused(c, armlink_NackReason_NACK_MALFORMED, "approach");
  c = grasp();
  c.body.move_to_pose.approach = -0.01f;
  expect_refused(c, armlink_NackReason_NACK_MALFORMED, "approach");
  c = grasp();
  c.body.move_to_pose.retreat = kInf;
  expect_refused(c, armlink_NackReason_NACK_MALFORMED, "retreat");
  c = grasp();
  c.body.move_to_pose.retreat = 5.0f;
  expect_refused(c, armlink_NackReason_NACK_MALFORMED, "retreat");
  c = grasp();
  c.body.move_to_pose.target.position.y = kNaN;
  expect_refused(c, armlink_NackReason_NACK_MALFORMED, "target.position");
  c = grasp();
  c.body.move_to_pose.target.orientation.w = kNaN;
  expect_refused(c, armlink_NackReason_NACK_BAD_QUATERNION, "target.orientation");
  c = grasp();
  c.body.move_to_pose.has_place = true;
  c.body.move_to_pose.place = c.body.move_to_pose.target;
  c.body.move_to_pose.place.position.z = -kInf;
  expect_refused(c, armlink_NackReason_NACK_MALFORMED, "place.position");
  c = grasp();
  c.body.move_to_pose.has_place = true;
  c.body.move_to_pose.place = c.body.move_to_pose.target;
  c.body.move_to_pose.place.orientation = {0.5f, 0.5f, 0, 0};
  expect_refused(c, armlink_NackReason_NACK_BAD_QUATERNION, "place.orientation");
}

armlink_Command set_config_with(void (*edit)(armlink_ArmConfig&)) {
  armlink_Command c = simple(armlink_Command_set_config_tag);
  c.body.set_config.has_config = true;
  armfw::config_to_wire(armfw::default_arm_config(), &c.body.set_config.config);
  edit(c.body.set_config.config);
  return c;
}

TEST(FieldRanges, SetConfigNamesEachField) {
  const auto bad = armlink_NackReason_NACK_BAD_CONFIG;
  expect_refused(set_config_with([](armlink_ArmConfig& w) { w.gripper_open_us = kNaN; }), bad,
                 "gripper_open_us");
  expect_refused(set_config_with([](armlink_ArmConfig& w) { w.gripper_closed_us = 9000; }), bad,
                 "gripper_closed_us");
  expect_refused(set_config_with([](armlink_ArmConfig& w) { w.base.position.x = kNaN; }), bad,
                 "base.position");
  expect_refused(set_config_with([](armlink_ArmConfig& w) { w.tool.position.z = kInf; }), bad,
                 "tool.position");
  expect_refused(set_config_with([](armlink_ArmConfig& w) { w.joints[3].v_max = kNaN; }), bad,
                 "joints[3].v_max");
  expect_refused(set_config_with([](armlink_ArmConfig& w) { w.joints[4].dh.a = kInf; }), bad,
                 "joints[4].dh.a");
  expect_refused(set_config_with([](armlink_ArmConfig& w) { w.joints[1].servo_center_us = 100; }),
                 bad, "joints[1].servo_center_us");
  expect_refused(set_config_with([](armlink_ArmConfig& w) { w.heartbeat_timeout_ms = 20; }), bad,
                 "heartbeat_timeout_ms");
  expect_refused(set_config_with([](armlink_ArmConfig& w) { w.servo_rate_hz = 1000; }), bad,
                 "servo_rate_hz");
  expect_refused(set_config_with([](armlink_ArmConfig& w) { w.gripper_time_s = -1; }), bad,
                 "gripper_time_s");
}

}  // namespace
