// Issue 13, fault 5: bytes the receiver loses reach the fault word and the telemetry. The HAL
// reports a running count (the board's USART1 interrupt, the emulator's receive ring).
#include <gtest/gtest.h>

#include <algorithm>

#include "emu/uart_rx.hpp"
#include "firmware_rig.hpp"

namespace {

using sg::fwtest::is_ack;
using sg::fwtest::move_joints;
using sg::fwtest::Rig;
using sg::fwtest::simple;

TEST(RxOverflow, OverrunRaisesTheFaultAndTelemetryAtOnce) {
  Rig rig;
  ASSERT_TRUE(rig.hello(4));
  rig.ticks(5);
  EXPECT_EQ(rig.arm().fault(), armlink_FaultCode_FAULT_NONE);
  const size_t before = rig.hal.out.size();
  rig.hal.overruns = 3;
  rig.ticks(1);
  EXPECT_EQ(rig.arm().fault(), armlink_FaultCode_FAULT_RX_OVERFLOW);
  // The change is told at once, not at the next telemetry period.
  ASSERT_GT(rig.hal.out.size(), before);
  const auto t = rig.last_telemetry();
  ASSERT_TRUE(t);
  EXPECT_EQ(t->fault, armlink_FaultCode_FAULT_RX_OVERFLOW);
  EXPECT_EQ(t->rx_overruns, 3u);
  EXPECT_EQ(rig.status().rx_overruns, 3u);
}

TEST(RxOverflow, DoesNotStopTheArmNorHideASeriousFault) {
  Rig rig;
  ASSERT_TRUE(rig.hello(4));
  ASSERT_TRUE(is_ack(rig.command(move_joints({1.0f, 0, 0, 0, 0, 0}))));
  rig.ticks(10);
  rig.hal.overruns = 1;
  rig.ticks(10);
  EXPECT_EQ(rig.arm().state(), armlink_ArmState_STATE_MOVING);
  EXPECT_EQ(rig.arm().fault(), armlink_FaultCode_FAULT_RX_OVERFLOW);
  // The next motion command clears it (the host has been heard since).
  ASSERT_TRUE(is_ack(rig.command(move_joints({0.5f, 0, 0, 0, 0, 0}))));
  EXPECT_EQ(rig.arm().fault(), armlink_FaultCode_FAULT_NONE);
  // A watchdog stop is more serious: an overrun during it leaves HOST_TIMEOUT in place.
  ASSERT_TRUE(rig.run_until(
      [](const armfw::Arm& a) { return a.fault() == armlink_FaultCode_FAULT_HOST_TIMEOUT; }, 2000,
      false));
  rig.hal.overruns = 2;
  rig.ticks(5, false);
  EXPECT_EQ(rig.arm().fault(), armlink_FaultCode_FAULT_HOST_TIMEOUT);
  EXPECT_EQ(rig.arm().rx_overruns(), 2u);
}

// The emulator's path: a receive ring too small for a frame loses bytes, and the firmware
// behind it reports them.
TEST(RxOverflow, EmulatorRingLosesBytesAndTheFirmwareSaysSo) {
  armfw::emu::UartRx rx(16);
  Rig rig;
  ASSERT_TRUE(rig.hello(4));
  armlink_Packet p = armlink_Packet_init_zero;
  p.seq = 1;
  p.which_body = armlink_Packet_command_tag;
  p.body.command = move_joints({0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f});
  uint8_t frame[armlink::kMaxFrame];
  const size_t n = armlink::packet_to_frame(p, frame, sizeof frame);
  ASSERT_GT(n, 16u);
  rx.receive(frame, n);
  EXPECT_EQ(rx.overruns(), uint32_t(n - 16));
  uint8_t out[64];
  const size_t k = rx.drain(out, sizeof out);
  EXPECT_EQ(k, 16u);
  EXPECT_EQ(rx.drain(out, sizeof out), 0u);
  rig.fw().on_rx(out, k);  // a truncated frame: never executed
  rig.hal.overruns = rx.overruns();
  rig.ticks(1);
  EXPECT_EQ(rig.arm().state(), armlink_ArmState_STATE_IDLE);
  EXPECT_EQ(rig.arm().fault(), armlink_FaultCode_FAULT_RX_OVERFLOW);
  EXPECT_EQ(rig.arm().rx_overruns(), uint32_t(n - 16));
  // A ring with room passes the same frame whole.
  armfw::emu::UartRx big(1024);
  big.receive(frame, n);
  EXPECT_EQ(big.overruns(), 0u);
  uint8_t whole[armlink::kMaxFrame];
  ASSERT_EQ(big.drain(whole, sizeof whole), n);
  EXPECT_TRUE(std::equal(whole, whole + n, frame));
}

}  // namespace
