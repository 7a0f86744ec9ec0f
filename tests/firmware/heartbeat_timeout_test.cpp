// Issue 13, fault 4: Hello.heartbeat_timeout_ms is applied for the session, within the bounds
// the firmware states (50..10000 ms, 0 = the configured one), and the HelloReply reports it.
#include <gtest/gtest.h>

#include "firmware_rig.hpp"

namespace {

using sg::fwtest::is_ack;
using sg::fwtest::move_joints;
using sg::fwtest::Rig;

// Starts a slow move, falls silent, and returns the ms until the watchdog stopped the arm.
int silence_until_stop(Rig& rig) {
  EXPECT_TRUE(is_ack(rig.command(move_joints({2.0f, 0, 0, 0, 0, 0}, 0.1f))));
  rig.ticks(1);
  int t = 0;
  while (rig.arm().fault() != armlink_FaultCode_FAULT_HOST_TIMEOUT && t < 20000) {
    rig.ticks(1, false);
    ++t;
  }
  return t;
}

TEST(HeartbeatTimeout, HelloRequestIsApplied) {
  Rig rig;
  const auto r = rig.hello(11, 200);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->heartbeat_timeout_ms, 200u);
  const int t = silence_until_stop(rig);
  EXPECT_GE(t, 199);
  EXPECT_LE(t, 202);
  EXPECT_NE(rig.arm().state(), armlink_ArmState_STATE_MOVING);
}

TEST(HeartbeatTimeout, ZeroKeepsTheConfiguredOne) {
  Rig rig;
  const auto r = rig.hello(11, 0);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->heartbeat_timeout_ms, 500u);
  const int t = silence_until_stop(rig);
  EXPECT_GE(t, 499);
  EXPECT_LE(t, 502);
}

TEST(HeartbeatTimeout, LongRequestKeepsTheArmMovingPastTheDefault) {
  Rig rig;
  ASSERT_TRUE(rig.hello(11, 2000));
  const int t = silence_until_stop(rig);
  EXPECT_GE(t, 1999);
  EXPECT_LE(t, 2002);
}

TEST(HeartbeatTimeout, OutOfBoundsRequestsAreClamped) {
  Rig low;
  auto r = low.hello(11, 5);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->heartbeat_timeout_ms, armfw::kMinHeartbeatTimeoutMs);
  EXPECT_LE(silence_until_stop(low), int(armfw::kMinHeartbeatTimeoutMs) + 2);
  Rig high;
  r = high.hello(11, 4000000000u);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->heartbeat_timeout_ms, armfw::kMaxHeartbeatTimeoutMs);
}

TEST(HeartbeatTimeout, RepeatedHelloChangesNothingNewSessionDoes) {
  Rig rig;
  ASSERT_TRUE(rig.hello(11, 300));
  auto r = rig.hello(11, 3000);  // a retransmission of the same session's Hello
  ASSERT_TRUE(r);
  EXPECT_EQ(r->heartbeat_timeout_ms, 300u);
  r = rig.hello(12, 0);  // a new session without a request: back to the configured one
  ASSERT_TRUE(r);
  EXPECT_EQ(r->heartbeat_timeout_ms, 500u);
}

}  // namespace
