// A MoveToPose is checked over many control ticks while the arm holds still, and answered only
// when the check is over (docs/protocol.md §5, "MoveToPose: a deferred reply"): retransmissions
// meanwhile get nothing, an accepted command or the watchdog ends the check with
// NACK_CANCELLED (answered before that command's own reply), a refused command does not, a
// new session drops it without a reply, and nothing the check did not verify ever moves.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <string>

#include "firmware_rig.hpp"

namespace {

using sg::fwtest::grasp;
using sg::fwtest::is_ack;
using sg::fwtest::is_nack;
using sg::fwtest::move_joints;
using sg::fwtest::Rig;
using sg::fwtest::simple;

// Replies with ack == seq among everything the firmware sent.
int replies_to(const Rig& rig, uint32_t seq) {
  int n = 0;
  for (const armlink_Packet& p : rig.hal.out)
    n += p.which_body == armlink_Packet_reply_tag && p.ack == seq ? 1 : 0;
  return n;
}

// Index of the first reply to seq sent at or after `from`, or -1.
int reply_index(const Rig& rig, uint32_t seq, size_t from = 0) {
  for (size_t i = from; i < rig.hal.out.size(); ++i)
    if (rig.hal.out[i].which_body == armlink_Packet_reply_tag && rig.hal.out[i].ack == seq)
      return int(i);
  return -1;
}

struct Pending {
  uint32_t seq = 0;
  float q[6] = {};
};

// Posts the default grasp; it must be accepted for checking: no reply yet, telemetry says so.
Pending post_grasp(Rig& rig, const armlink_Command& c = grasp()) {
  Pending p;
  p.seq = rig.next_seq();
  for (int i = 0; i < 6; ++i) p.q[i] = rig.arm().q_cmd()[i];
  EXPECT_FALSE(rig.post(p.seq, c).has_value()) << "a MoveToPose was answered before its check";
  EXPECT_EQ(rig.arm().checking_seq(), p.seq);
  return p;
}

void expect_held(const Rig& rig, const Pending& p, const char* when) {
  for (int i = 0; i < 6; ++i) EXPECT_EQ(rig.arm().q_cmd()[i], p.q[i]) << when << ": joint " << i;
  EXPECT_NE(rig.arm().state(), armlink_ArmState_STATE_MOVING) << when;
}

TEST(DeferredCheck, MoveToPoseIsAnsweredOnlyWhenItsCheckIsOverAndNothingMovesBefore) {
  Rig rig;
  ASSERT_TRUE(rig.hello(11));
  const Pending p = post_grasp(rig);
  const armlink_Telemetry st = rig.status();  // GetStatus does not end the check
  EXPECT_EQ(st.checking_seq, p.seq);
  EXPECT_EQ(st.state, armlink_ArmState_STATE_IDLE);
  // last_seq >= N means N has taken effect: not the MoveToPose yet, nor the GetStatus after it.
  EXPECT_EQ(st.last_seq, p.seq - 1);
  int ticks = 0;
  while (reply_index(rig, p.seq) < 0 && ticks < 1000) {
    expect_held(rig, p, "during the check");
    rig.ticks(1);
    ++ticks;
  }
  const int at = reply_index(rig, p.seq);
  ASSERT_GE(at, 0) << "no reply after 1000 ticks";
  EXPECT_TRUE(is_ack(rig.hal.out[at].body.reply));
  // The check ran over the ticks, as documented: kCheckSolvesPerTick IK solutions per tick,
  // a line's first point (every branch) counting three; a tick between the lines and one for
  // the verdict: 2 x (1 + 126 / 4) + 2 = 68.
  static_assert(armfw::Arm::kCheckSolvesPerTick == 4);
  EXPECT_EQ(ticks, 68);
  EXPECT_LE(ticks, 100) << "the documented bound (docs/protocol.md §5)";
  EXPECT_EQ(rig.arm().checking_seq(), 0u);
  EXPECT_EQ(rig.arm().state(), armlink_ArmState_STATE_MOVING);
  EXPECT_EQ(rig.arm().phase(), armlink_MotionPhase_PHASE_TO_PREGRASP);
  // The telemetry of that tick follows the Ack and reports the motion.
  bool told = false;
  for (size_t i = size_t(at) + 1; i < rig.hal.out.size(); ++i)
    if (rig.hal.out[i].which_body == armlink_Packet_reply_tag && rig.hal.out[i].ack == 0 &&
        rig.hal.out[i].body.reply.which_body == armlink_Reply_telemetry_tag) {
      EXPECT_EQ(rig.hal.out[i].body.reply.body.telemetry.state, armlink_ArmState_STATE_MOVING);
      EXPECT_EQ(rig.hal.out[i].body.reply.body.telemetry.checking_seq, 0u);
      EXPECT_GE(rig.hal.out[i].body.reply.body.telemetry.last_seq, p.seq);
      told = true;
      break;
    }
  EXPECT_TRUE(told);
  ASSERT_TRUE(rig.run_until(
      [](const armfw::Arm& a) { return a.phase() == armlink_MotionPhase_PHASE_DONE; }, 20000));
  EXPECT_EQ(replies_to(rig, p.seq), 1);
}

TEST(DeferredCheck, RetransmissionsWhileCheckingGetNothingAndAfterwardsTheSameReply) {
  Rig rig;
  ASSERT_TRUE(rig.hello(12));
  const Pending p = post_grasp(rig);
  rig.ticks(5);
  const uint32_t executed = rig.status().executed;  // GetStatus counts itself
  // The host's retransmission (no answer within its timeout): not answered, not executed.
  EXPECT_FALSE(rig.post(p.seq, grasp()).has_value());
  EXPECT_EQ(rig.status().executed, executed + 1);
  EXPECT_EQ(rig.arm().checking_seq(), p.seq);
  ASSERT_TRUE(rig.run_until([&](const armfw::Arm&) { return reply_index(rig, p.seq) >= 0; }, 200));
  const armlink_Reply first = rig.hal.out[reply_index(rig, p.seq)].body.reply;
  ASSERT_TRUE(is_ack(first));
  // Once answered, a retransmission gets the cached answer again and changes nothing.
  const std::optional<armlink_Reply> again = rig.post(p.seq, grasp());
  ASSERT_TRUE(again.has_value());
  EXPECT_TRUE(is_ack(*again));
  EXPECT_EQ(again->body.ack.seq, first.body.ack.seq);
  EXPECT_EQ(rig.status().executed, executed + 2);
}

// Each accepted command ends the check: the MoveToPose is answered NACK_CANCELLED naming the
// command's seq, before that command's own reply, and no grasp ever runs.
void expect_cancelled_by(const armlink_Command& c, armlink_ArmState after) {
  Rig rig;
  ASSERT_TRUE(rig.hello(13));
  const Pending p = post_grasp(rig);
  rig.ticks(10);
  const size_t from = rig.hal.out.size();
  const uint32_t seq = rig.next_seq();
  const std::optional<armlink_Reply> r = rig.post(seq, c);
  ASSERT_TRUE(r.has_value());
  const int ic = reply_index(rig, p.seq, from), ir = reply_index(rig, seq, from);
  ASSERT_GE(ic, 0) << "the cancelled check was not answered";
  EXPECT_LT(ic, ir) << "the check's answer must come first";
  const armlink_Reply& cr = rig.hal.out[ic].body.reply;
  EXPECT_TRUE(is_nack(cr, armlink_NackReason_NACK_CANCELLED));
  EXPECT_NE(std::string(cr.body.nack.detail).find("seq " + std::to_string(seq)), std::string::npos)
      << cr.body.nack.detail;
  EXPECT_EQ(rig.arm().checking_seq(), 0u);
  EXPECT_EQ(rig.arm().state(), after);
  for (int t = 0; t < 3000; ++t) {
    rig.ticks(1);
    const armlink_MotionPhase ph = rig.arm().phase();
    ASSERT_FALSE(ph >= armlink_MotionPhase_PHASE_TO_PREGRASP &&
                 ph <= armlink_MotionPhase_PHASE_RELEASE)
        << "the cancelled grasp ran (phase " << ph << " at tick " << t << ")";
  }
  EXPECT_EQ(replies_to(rig, p.seq), 1);
}

TEST(DeferredCheck, StopEndsTheCheck) {
  expect_cancelled_by(simple(armlink_Command_stop_tag), armlink_ArmState_STATE_STOPPED);
}
TEST(DeferredCheck, EStopEndsTheCheck) {
  expect_cancelled_by(simple(armlink_Command_estop_tag), armlink_ArmState_STATE_ESTOP);
}
TEST(DeferredCheck, MoveJointsEndsTheCheck) {
  expect_cancelled_by(move_joints({0.1f, 0.1f, 0.1f, 0.1f, 0.1f, 0.1f}),
                      armlink_ArmState_STATE_MOVING);
}
TEST(DeferredCheck, GripAndResetEndTheCheck) {
  armlink_Command g = simple(armlink_Command_grip_tag);
  g.body.grip.close = true;
  expect_cancelled_by(g, armlink_ArmState_STATE_IDLE);
  expect_cancelled_by(simple(armlink_Command_reset_tag), armlink_ArmState_STATE_IDLE);
}
TEST(DeferredCheck, ANewMoveToPoseSupersedesTheOneUnderCheck) {
  Rig rig;
  ASSERT_TRUE(rig.hello(14));
  const Pending a = post_grasp(rig);
  rig.ticks(10);
  const Pending b = post_grasp(rig, grasp(0.18f, -0.04f, 0.06f));
  ASSERT_EQ(replies_to(rig, a.seq), 1);
  EXPECT_TRUE(is_nack(rig.hal.out[reply_index(rig, a.seq)].body.reply,
                      armlink_NackReason_NACK_CANCELLED));
  ASSERT_TRUE(rig.run_until([&](const armfw::Arm&) { return reply_index(rig, b.seq) >= 0; }, 200));
  EXPECT_TRUE(is_ack(rig.hal.out[reply_index(rig, b.seq)].body.reply));
}

TEST(DeferredCheck, ARefusedCommandLeavesTheCheckRunning) {
  Rig rig;
  ASSERT_TRUE(rig.hello(15));
  const Pending p = post_grasp(rig);
  rig.ticks(10);
  armlink_Command bad = move_joints({0, 0, std::numeric_limits<float>::quiet_NaN(), 0, 0, 0});
  EXPECT_TRUE(is_nack(rig.command(bad), armlink_NackReason_NACK_MALFORMED));
  armlink_Command far = grasp();
  far.body.move_to_pose.approach = -1;  // fields out of range: refused, the check goes on
  EXPECT_TRUE(is_nack(rig.command_seq(rig.next_seq(), far), armlink_NackReason_NACK_MALFORMED));
  EXPECT_EQ(rig.command(simple(armlink_Command_get_config_tag)).which_body,
            armlink_Reply_config_tag);
  EXPECT_EQ(rig.arm().checking_seq(), p.seq);
  EXPECT_EQ(replies_to(rig, p.seq), 0);
  ASSERT_TRUE(rig.run_until([&](const armfw::Arm&) { return reply_index(rig, p.seq) >= 0; }, 200));
  EXPECT_TRUE(is_ack(rig.hal.out[reply_index(rig, p.seq)].body.reply));
}

TEST(DeferredCheck, TheWatchdogEndsTheCheck) {
  Rig rig;
  ASSERT_TRUE(rig.hello(16, 60));  // 60 ms watchdog: shorter than the check
  const Pending p = post_grasp(rig);
  ASSERT_TRUE(rig.run_until([&](const armfw::Arm&) { return reply_index(rig, p.seq) >= 0; }, 200,
                            false));
  const armlink_Reply& r = rig.hal.out[reply_index(rig, p.seq)].body.reply;
  EXPECT_TRUE(is_nack(r, armlink_NackReason_NACK_CANCELLED));
  EXPECT_NE(std::string(r.body.nack.detail).find("watchdog"), std::string::npos);
  EXPECT_EQ(rig.arm().state(), armlink_ArmState_STATE_STOPPED);
  EXPECT_EQ(rig.arm().fault(), armlink_FaultCode_FAULT_HOST_TIMEOUT);
  expect_held(rig, p, "after the watchdog");
}

TEST(DeferredCheck, ANewSessionDropsTheCheckWithoutAReply) {
  Rig rig;
  ASSERT_TRUE(rig.hello(17));
  const Pending p = post_grasp(rig);
  rig.ticks(10);
  ASSERT_TRUE(rig.hello(18));  // the host restarted
  EXPECT_EQ(rig.arm().checking_seq(), 0u);
  rig.ticks(300);
  // Its seq belongs to the old session: an answer would be taken for the new session's command
  // of the same number.
  EXPECT_EQ(replies_to(rig, p.seq), 0);
  expect_held(rig, p, "after the new session");
}

TEST(DeferredCheck, AGraspWhosePathFailsIsRefusedAfterItsCheck) {
  Rig rig;
  ASSERT_TRUE(rig.hello(19));
  // The target and the pre-grasp are reachable; the retreat 0.5 m up is not: found by the walk.
  armlink_Command c = grasp();
  c.body.move_to_pose.retreat = 0.5f;
  const Pending p = post_grasp(rig, c);
  ASSERT_TRUE(rig.run_until([&](const armfw::Arm&) { return reply_index(rig, p.seq) >= 0; }, 200));
  EXPECT_TRUE(is_nack(rig.hal.out[reply_index(rig, p.seq)].body.reply,
                      armlink_NackReason_NACK_UNREACHABLE));
  expect_held(rig, p, "after the refusal");
  EXPECT_EQ(rig.arm().state(), armlink_ArmState_STATE_IDLE);
  // A target out of reach is refused at once (its pre-grasp IK runs in the command).
  armlink_Reply r = rig.command(grasp(0.9f, 0.0f, 0.05f));
  EXPECT_TRUE(is_nack(r, armlink_NackReason_NACK_UNREACHABLE));
}

}  // namespace
