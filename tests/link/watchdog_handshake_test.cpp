// The host watchdog agreed at the handshake: the client asks for one, the controller says which
// it applies (clamped to its bounds), and a watchdog shorter than two heartbeat periods is
// refused at connect instead of stopping the arm between two heartbeats.
#include <gtest/gtest.h>

#include <string>

#include "emu_fixture.hpp"

namespace {

sg::link::HelloInfo connect_with(const std::string& port, uint32_t watchdog_ms,
                                 unsigned heartbeat_ms = 100) {
  sg::link::ClientOptions o;
  o.watchdog_ms = watchdog_ms;
  o.heartbeat_ms = heartbeat_ms;
  sg::link::ArmClient c(port, o);
  return c.connect();
}

TEST(WatchdogHandshake, TheControllerReportsTheWatchdogInForce) {
  sg::test::EmuRig rig;
  EXPECT_EQ(connect_with(rig.host_port, 750).heartbeat_timeout_ms, 750u);
  // 0: the arm file's own (desktop6: 500 ms).
  EXPECT_EQ(connect_with(rig.host_port, 0).heartbeat_timeout_ms, 500u);
  // Above the firmware's bound (10 s): clamped, and said so.
  EXPECT_EQ(connect_with(rig.host_port, 60000).heartbeat_timeout_ms, 10000u);
}

TEST(WatchdogHandshake, AWatchdogShorterThanTwoHeartbeatsIsRefusedAtConnect) {
  sg::test::EmuRig rig;
  try {
    connect_with(rig.host_port, 150, 100);
    FAIL() << "connected with a 150 ms watchdog and 100 ms heartbeats";
  } catch (const sg::link::LinkError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("host watchdog of 150 ms"), std::string::npos) << m;
    EXPECT_NE(m.find("2 x 100 ms"), std::string::npos) << m;
  }
  // Below the firmware's bound (50 ms) it is raised to 50, still too short for 100 ms heartbeats.
  EXPECT_THROW(connect_with(rig.host_port, 10, 100), sg::link::LinkError);
  // The same watchdog is fine with heartbeats twice as often.
  EXPECT_EQ(connect_with(rig.host_port, 150, 50).heartbeat_timeout_ms, 150u);
}

}  // namespace
