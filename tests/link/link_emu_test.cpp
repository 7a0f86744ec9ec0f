// The host client against the real firmware core in armfw-emu, over a real pseudo-terminal.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include <unistd.h>

#include "arm/arm_yaml.hpp"
#include "codec/frame.hpp"
#include "codec/packet.hpp"
#include "emu_fixture.hpp"

namespace {

using namespace std::chrono_literals;
using sg::link::ArmClient;

// Polls status until joint j has moved past `beyond` (emulated time runs slower on a loaded
// machine, so tests wait for positions, not for wall-clock time).
void wait_until_past(ArmClient& arm, int j, float beyond) {
  for (int i = 0; i < 300; ++i) {
    const auto t = arm.status();
    if (t && t->q_cmd[j] > beyond) return;
    std::this_thread::sleep_for(10ms);
  }
  FAIL() << "joint " << j << " never passed " << beyond;
}

TEST(LinkEmu, HandshakeReportsTheController) {
  sg::test::EmuRig rig;
  ArmClient arm(rig.host_port);
  const auto hi = arm.connect();
  EXPECT_EQ(hi.protocol_version, uint32_t(armlink_ProtocolVersion_PROTOCOL_VERSION_CURRENT));
  EXPECT_EQ(hi.joint_count, 6u);
  EXPECT_EQ(hi.arm_model, "sg-desktop6");
  EXPECT_NE(hi.firmware_build.find("armfw"), std::string::npos);
}

TEST(LinkEmu, JointMoveWithLiveTelemetry) {
  sg::test::EmuRig rig;
  ArmClient arm(rig.host_port);
  arm.connect();
  std::mutex mu;
  std::vector<armlink_Telemetry> seen;
  arm.on_telemetry([&](const armlink_Telemetry& t) {
    std::lock_guard<std::mutex> lk(mu);
    seen.push_back(t);
  });
  const std::vector<float> target{0.6f, -0.4f, 0.3f, 0.2f, -0.5f, 0.1f};
  const auto r = arm.move_joints(target);
  ASSERT_TRUE(r.ok) << r.error_text();
  const auto fin = arm.wait_idle(10s);
  ASSERT_TRUE(fin.has_value());
  EXPECT_EQ(fin->state, armlink_ArmState_STATE_IDLE);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(fin->q_cmd[i], target[i], 1e-4) << "joint " << i;

  std::this_thread::sleep_for(300ms);  // let the simulated servos settle
  const auto st = arm.status();
  ASSERT_TRUE(st.has_value());
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(st->q[i], target[i], 2e-3) << "joint " << i;

  std::lock_guard<std::mutex> lk(mu);
  int moving = 0;
  double max_lag = 0;
  for (const auto& t : seen) {
    if (t.state == armlink_ArmState_STATE_MOVING) ++moving;
    for (int i = 0; i < 6; ++i) max_lag = std::max(max_lag, double(std::fabs(t.q[i] - t.q_cmd[i])));
  }
  EXPECT_GE(moving, 3) << "telemetry during the move";
  EXPECT_GT(max_lag, 1e-3) << "measured positions must lag the command (simulated servos)";
}

TEST(LinkEmu, StopDeceleratesToRestShortOfTheTarget) {
  sg::test::EmuRig rig;
  ArmClient arm(rig.host_port);
  arm.connect();
  ASSERT_TRUE(arm.move_joints({2.0f, 0, 0, 0, 0, 0}, 0.3f).ok);
  wait_until_past(arm, 0, 0.1f);
  ASSERT_TRUE(arm.stop().ok);
  const auto fin = arm.wait_idle(5s);
  ASSERT_TRUE(fin.has_value());
  EXPECT_EQ(fin->state, armlink_ArmState_STATE_STOPPED);
  EXPECT_LT(fin->q_cmd[0], 1.9f);
  EXPECT_GT(fin->q_cmd[0], 0.1f);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(fin->qd[i], 0.0f);
}

TEST(LinkEmu, EmergencyStopHoldsAndRefusesMotionUntilReset) {
  sg::test::EmuRig rig;
  ArmClient arm(rig.host_port);
  arm.connect();
  ASSERT_TRUE(arm.move_joints({0, 1.5f, 0, 0, 0, 0}, 0.3f).ok);
  wait_until_past(arm, 1, 0.1f);
  ASSERT_TRUE(arm.estop().ok);
  const auto a = arm.status();
  std::this_thread::sleep_for(200ms);
  const auto b = arm.status();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(b->state, armlink_ArmState_STATE_ESTOP);
  EXPECT_GT(a->q_cmd[1], 0.01f);
  EXPECT_EQ(a->q_cmd[1], b->q_cmd[1]) << "held, not decelerating";
  const auto refused = arm.move_joints({0, 0, 0, 0, 0, 0});
  EXPECT_FALSE(refused.ok);
  EXPECT_EQ(refused.reason, armlink_NackReason_NACK_BAD_STATE);
  ASSERT_TRUE(arm.reset().ok);
  EXPECT_TRUE(arm.move_joints({0, 0, 0, 0, 0, 0}).ok);
}

TEST(LinkEmu, OutOfRangeJointTargetIsRefusedAndNothingMoves) {
  sg::test::EmuRig rig;
  ArmClient arm(rig.host_port);
  arm.connect();
  const auto r = arm.move_joints({0, 3.0f, 0, 0, 0, 0});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.reason, armlink_NackReason_NACK_OUT_OF_LIMITS);
  EXPECT_NE(r.detail.find("q2"), std::string::npos) << r.detail;
  const auto wrong_count = arm.move_joints({0, 0.1f});
  EXPECT_EQ(wrong_count.reason, armlink_NackReason_NACK_MALFORMED);
  const auto st = arm.status();
  ASSERT_TRUE(st);
  EXPECT_EQ(st->state, armlink_ArmState_STATE_IDLE);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(st->q_cmd[i], 0.0f);
}

// Reads telemetry without ever sending: watches the arm after the host is gone. Times are
// seconds since t0.
std::vector<std::pair<double, armlink_Telemetry>> watch(const std::string& port,
                                                        std::chrono::steady_clock::time_point t0,
                                                        std::chrono::milliseconds how_long) {
  sg::link::SerialTransport line(port, 115200);
  armlink::Deframer d;
  std::vector<std::pair<double, armlink_Telemetry>> out;
  uint8_t buf[512];
  while (std::chrono::steady_clock::now() - t0 < how_long) {
    const size_t n = line.read(buf, sizeof buf, 10);
    for (size_t i = 0; i < n; ++i) {
      if (!d.push(buf[i])) continue;
      armlink_Packet p;
      if (armlink::packet_from_payload(d.payload(), d.size(), &p) &&
          p.which_body == armlink_Packet_reply_tag &&
          p.body.reply.which_body == armlink_Reply_telemetry_tag) {
        const double t =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        out.emplace_back(t, p.body.reply.body.telemetry);
      }
    }
  }
  return out;
}

TEST(LinkEmu, HostKilledMidMoveArmStopsWithinWatchdogTime) {
  sg::test::EmuRig rig;
  // A real host process, killed without a word in the middle of a slow move.
  sg::test::ChildProcess host({sg::test::bin_path("stereograsp").string(), "arm", "--port",
                               rig.host_port, "move-joints", "2.0", "0", "0", "0", "0", "0",
                               "--speed", "0.2", "--wait"});
  ASSERT_NE(host.read_line(5s).find("connected"), std::string::npos);
  std::this_thread::sleep_for(500ms);
  const auto killed = std::chrono::steady_clock::now();
  host.signal(SIGKILL);
  host.wait();
  const auto seen = watch(rig.host_port, killed, 2500ms);
  ASSERT_FALSE(seen.empty());
  // On a loaded machine the watcher may open the line only after the stop: then the first
  // frame must already be the watchdog's stop (and its time bounds the stop from above).
  const auto first = seen.front().second.state;
  EXPECT_TRUE(first == armlink_ArmState_STATE_MOVING || first == armlink_ArmState_STATE_STOPPED)
      << "state " << first << " when the host died";
  double stopped_at = -1;
  for (const auto& [t, tel] : seen) {
    if (tel.state == armlink_ArmState_STATE_STOPPED) {
      EXPECT_EQ(tel.fault, armlink_FaultCode_FAULT_HOST_TIMEOUT);
      stopped_at = t;
      break;
    }
  }
  ASSERT_GE(stopped_at, 0) << "the arm never stopped";
  // Since the kill: watchdog 500 ms + deceleration from <= 0.4 rad/s at 8 rad/s^2 (50 ms) +
  // telemetry period, + scheduling slack on a loaded machine.
  EXPECT_LT(stopped_at, 0.5 + 0.05 + 0.6);
  EXPECT_LT(seen.back().second.q_cmd[0], 1.0f) << "did not keep going to the target";
}

TEST(LinkEmu, FaultyLineEveryCommandExecutedExactlyOnce) {
  sg::test::EmuRig rig(
      {"--ber", "1e-3", "--loss", "0.01", "--dup", "0.01", "--delay", "0.02", "--seed", "5"}, true);
  ArmClient arm(rig.host_port);
  arm.connect();
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> q(-0.8f, 0.8f);
  int answered = 0;
  for (int i = 0; i < 300; ++i) {
    sg::link::Result r;
    switch (i % 4) {
      case 0:
        r = arm.move_joints({q(rng), q(rng), q(rng), q(rng), q(rng), q(rng)});
        break;
      case 1:
        r = arm.grip(i % 8 == 1);
        break;
      case 2:
        r.ok = arm.status().has_value();
        break;
      default:
        r.ok = arm.get_config().has_value();
        break;
    }
    EXPECT_TRUE(r.ok) << "command " << i << ": " << r.error_text();
    answered += r.ok;
  }
  EXPECT_EQ(answered, 300);
  const auto st = arm.status();
  ASSERT_TRUE(st);
  EXPECT_EQ(st->executed, arm.commands_sent());
  EXPECT_EQ(st->command_digest, arm.command_digest())
      << "some command was executed twice or corrupted";
  const auto s = arm.stats();
  EXPECT_GT(s.retransmits, 0u) << "the relay injected no loss?";
  EXPECT_GT(s.rx_errors + st->rx_errors, 0u) << "the relay injected no corruption?";
  std::printf(
      "faulty line: %llu retransmits, host rx errors %llu, mcu rx errors %u, duplicate replies "
      "%llu\n",
      (unsigned long long)s.retransmits, (unsigned long long)s.rx_errors, st->rx_errors,
      (unsigned long long)s.duplicate_replies);
}

TEST(LinkCli, BadInputGivesClearErrorsAndExecutesNothing) {
  std::string out;
  EXPECT_NE(sg::test::run_cli("arm --port /dev/does-not-exist status", &out), 0);
  EXPECT_NE(out.find("/dev/does-not-exist"), std::string::npos) << out;

  sg::test::EmuRig rig;
  const std::string bad = ::testing::TempDir() + "/garbage.yaml";
  FILE* f = std::fopen(bad.c_str(), "w");
  std::fputs("%YAML:1.0\njoints: [ this is not an arm\n", f);
  std::fclose(f);
  EXPECT_NE(sg::test::run_cli("arm --port " + rig.host_port + " config set " + bad, &out), 0);
  EXPECT_NE(out.find("garbage.yaml"), std::string::npos) << out;

  EXPECT_NE(
      sg::test::run_cli("arm --port " + rig.host_port + " --json move-joints 0 4.0 0 0 0 0", &out),
      0);
  EXPECT_NE(out.find("out_of_limits"), std::string::npos) << out;
  EXPECT_NE(sg::test::run_cli("arm --port " + rig.host_port + " move-joints 0 abc 0 0 0 0", &out),
            0);
  EXPECT_NE(out.find("abc"), std::string::npos) << out;

  // Nothing of the above moved the arm.
  ASSERT_EQ(sg::test::run_cli("arm --port " + rig.host_port + " --json status", &out), 0) << out;
  EXPECT_NE(out.find("\"q_cmd\":[0.0,0.0,0.0,0.0,0.0,0.0]"), std::string::npos) << out;
}

}  // namespace

namespace {

TEST(LinkEmu, GraspSequenceReportsEveryPhase) {
  sg::test::EmuRig rig;
  ArmClient arm(rig.host_port);
  arm.connect();
  std::mutex mu;
  std::vector<armlink_MotionPhase> phases;
  arm.on_telemetry([&](const armlink_Telemetry& t) {
    std::lock_guard<std::mutex> lk(mu);
    if (phases.empty() || phases.back() != t.phase) phases.push_back(t.phase);
  });
  // Tool pointing straight down, 0.20 m in front of the base, 0.05 m above it.
  armfw::Pose3 target;
  target.p[0] = 0.20f;
  target.p[2] = 0.05f;
  target.q[0] = 0;
  target.q[1] = 1;
  const auto r = arm.move_to_pose(target, 0.05f, 0.04f, true);
  ASSERT_TRUE(r.ok) << r.error_text();
  const auto fin = arm.wait_idle(20s);
  ASSERT_TRUE(fin);
  EXPECT_EQ(fin->phase, armlink_MotionPhase_PHASE_DONE);
  EXPECT_TRUE(fin->gripper_closed);
  // After the retreat the TCP sits 0.04 m above the grasp point (tool -z is world +z here).
  ASSERT_TRUE(fin->has_tcp);
  EXPECT_NEAR(fin->tcp.position.x, 0.20, 1e-3);
  EXPECT_NEAR(fin->tcp.position.y, 0.0, 1e-3);
  EXPECT_NEAR(fin->tcp.position.z, 0.09, 1e-3);
  std::lock_guard<std::mutex> lk(mu);
  const std::vector<armlink_MotionPhase> want{
      armlink_MotionPhase_PHASE_TO_PREGRASP, armlink_MotionPhase_PHASE_APPROACH,
      armlink_MotionPhase_PHASE_GRIP, armlink_MotionPhase_PHASE_RETREAT,
      armlink_MotionPhase_PHASE_DONE};
  size_t k = 0;
  for (auto p : phases)
    if (k < want.size() && p == want[k]) ++k;
  std::string seen;
  for (auto p : phases) seen += std::string(sg::link::phase_name(p)) + " ";
  EXPECT_EQ(k, want.size()) << "phases seen in telemetry out of order or missing: " << seen;
}

TEST(LinkEmu, UnreachablePoseIsRefusedWithAReason) {
  sg::test::EmuRig rig;
  ArmClient arm(rig.host_port);
  arm.connect();
  armfw::Pose3 far;
  far.p[0] = 1.0f;  // reach is ~0.35 m
  far.q[0] = 0;
  far.q[1] = 1;
  const auto r = arm.move_to_pose(far, 0.05f, 0.05f, true);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.reason, armlink_NackReason_NACK_UNREACHABLE) << r.error_text();
  armfw::Pose3 bad = far;
  bad.p[0] = 0.2f;
  bad.q[1] = 0.5f;  // not unit length
  EXPECT_EQ(arm.move_to_pose(bad, 0, 0, true).reason, armlink_NackReason_NACK_BAD_QUATERNION);
  const auto st = arm.status();
  ASSERT_TRUE(st);
  EXPECT_EQ(st->state, armlink_ArmState_STATE_IDLE);
}

TEST(ArmFiles, FirmwareDefaultIsTheShippedDesktopArm) {
  const armfw::ArmConfig file =
      sg::arm::load_arm_yaml(sg::test::source_path("firmware/arms/desktop6.yaml"));
  const armfw::ArmConfig def = armfw::default_arm_config();
  EXPECT_STREQ(file.arm_model, def.arm_model);
  for (int i = 0; i < 6; ++i) {
    const auto &a = file.joints[i], &b = def.joints[i];
    EXPECT_NEAR(a.dh.a, b.dh.a, 1e-6);
    EXPECT_NEAR(a.dh.alpha, b.dh.alpha, 1e-6);
    EXPECT_NEAR(a.dh.d, b.dh.d, 1e-6);
    EXPECT_NEAR(a.dh.theta_offset, b.dh.theta_offset, 1e-6);
    EXPECT_NEAR(a.q_min, b.q_min, 1e-6);
    EXPECT_NEAR(a.q_max, b.q_max, 1e-6);
    EXPECT_NEAR(a.v_max, b.v_max, 1e-6);
    EXPECT_NEAR(a.a_max, b.a_max, 1e-6);
    EXPECT_NEAR(a.j_max, b.j_max, 1e-6);
    EXPECT_EQ(a.direction, b.direction);
    EXPECT_NEAR(a.servo_us_per_rad, b.servo_us_per_rad, 1e-3);
  }
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(file.tool.p[k], def.tool.p[k], 1e-6);
}

}  // namespace

namespace {

// The emulator persists through the board's two-slot store into a file (--config-store): a
// persisted configuration is what a restarted controller boots with, a store that cannot be
// written is reported (NACK_FLASH, applied but not stored), refused tables change nothing.
TEST(LinkEmu, ConfigurationSetGetAndRefusals) {
  const std::filesystem::path store = std::filesystem::temp_directory_path() /
                                      ("sg-emu-config-" + std::to_string(::getpid()) + ".bin");
  std::filesystem::remove(store);
  auto start_emu = [](const std::string& store_path) {
    return std::make_unique<sg::test::ChildProcess>(std::vector<std::string>{
        sg::test::bin_path("armfw-emu").string(), "--config-store", store_path});
  };
  armfw::ArmConfig cfg =
      sg::arm::load_arm_yaml(sg::test::source_path("firmware/arms/puma560.yaml"));
  {
    auto emu = start_emu(store.string());
    ArmClient arm(emu->read_line());
    arm.connect();
    const auto before = arm.get_config();
    ASSERT_TRUE(before);
    ASSERT_STRNE(before->arm_model, cfg.arm_model) << "a fresh store boots with the defaults";
    const auto ok = arm.set_config(cfg, true);
    ASSERT_TRUE(ok.ok) << ok.error_text();
    const auto got = arm.get_config();
    ASSERT_TRUE(got);
    EXPECT_STREQ(got->arm_model, cfg.arm_model);
    for (int i = 0; i < 6; ++i) {
      EXPECT_FLOAT_EQ(got->joints[i].dh.a, cfg.joints[i].dh.a);
      EXPECT_FLOAT_EQ(got->joints[i].dh.d, cfg.joints[i].dh.d);
      EXPECT_FLOAT_EQ(got->joints[i].q_max, cfg.joints[i].q_max);
    }
    armfw::ArmConfig bad = cfg;
    bad.joints[2].q_min = 1.0f;
    bad.joints[2].q_max = -1.0f;
    const auto r1 = arm.set_config(bad, true);
    EXPECT_EQ(r1.reason, armlink_NackReason_NACK_BAD_CONFIG);
    EXPECT_NE(r1.detail.find("joints[2]"), std::string::npos) << r1.detail;
    armfw::ArmConfig odd = cfg;
    odd.joints[1].dh.alpha = 0.7f;  // joints 2 and 3 no longer parallel: no closed form
    const auto r2 = arm.set_config(odd, true);
    EXPECT_EQ(r2.reason, armlink_NackReason_NACK_UNSUPPORTED_ARM) << r2.error_text();
    // The refused tables changed nothing.
    const auto still = arm.get_config();
    ASSERT_TRUE(still);
    EXPECT_FLOAT_EQ(still->joints[1].dh.alpha, cfg.joints[1].dh.alpha);
    EXPECT_FLOAT_EQ(still->joints[2].q_min, cfg.joints[2].q_min);
  }
  {
    // A restart boots with what was persisted, not with the defaults nor a refused table.
    auto emu = start_emu(store.string());
    ArmClient arm(emu->read_line());
    arm.connect();
    const auto got = arm.get_config();
    ASSERT_TRUE(got);
    EXPECT_STREQ(got->arm_model, cfg.arm_model);
    for (int i = 0; i < 6; ++i) {
      EXPECT_FLOAT_EQ(got->joints[i].dh.alpha, cfg.joints[i].dh.alpha);
      EXPECT_FLOAT_EQ(got->joints[i].q_min, cfg.joints[i].q_min);
      EXPECT_FLOAT_EQ(got->joints[i].home, cfg.joints[i].home);
    }
  }
  {
    // A store that cannot be written: the configuration is applied, the NACK says not stored.
    auto emu = start_emu((store.parent_path() / "no-such-dir" / "config.bin").string());
    ArmClient arm(emu->read_line());
    arm.connect();
    const auto r = arm.set_config(cfg, true);
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.reason, armlink_NackReason_NACK_FLASH) << r.error_text();
    const auto got = arm.get_config();
    ASSERT_TRUE(got);
    EXPECT_STREQ(got->arm_model, cfg.arm_model);
  }
  std::filesystem::remove(store);
}

}  // namespace
