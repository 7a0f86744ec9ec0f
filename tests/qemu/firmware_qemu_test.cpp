// The real armfw.elf (the STM32F4 build) on QEMU's netduinoplus2: the integration scenarios of
// the emulator, against the binary that ships. Driven through `stereograsp arm` and sg_link.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "link/arm_client.hpp"
#include "qemu_machine.hpp"
#include "test_data.hpp"

namespace {

using namespace std::chrono_literals;
using nlohmann::json;

struct CliResult {
  int status = -1;
  std::string output;
  json doc;  // the JSON line of --json output, if any
};

CliResult run_cli(const std::string& args) {
  CliResult r;
  const std::string cmd = sg::test::bin_path("stereograsp").string() + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), int(buf.size()), p)) r.output += buf.data();
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  size_t start = 0;
  while (start < r.output.size()) {
    size_t end = r.output.find('\n', start);
    if (end == std::string::npos) end = r.output.size();
    const std::string line = r.output.substr(start, end - start);
    if (!line.empty() && line[0] == '{') r.doc = json::parse(line, nullptr, false);
    start = end + 1;
  }
  return r;
}

class FirmwareOnQemu : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const std::string why = sg::test::guest_missing("armfw.elf", elf_); !why.empty())
      GTEST_SKIP() << why;
    start({});
  }

  void start(const std::vector<std::string>& extra) {
    relay_.reset();
    machine_.reset();
    machine_ = std::make_unique<sg::test::QemuMachine>(elf_, extra);
    relay_ = std::make_unique<sg::test::SerialRelay>(machine_->serial_fd());
    banner_ = relay_->wait_ready(10s);
    ASSERT_TRUE(banner_.has_value()) << "no READY banner from " << elf_ << " within 10 s";
  }

  std::string arm(const std::string& args) const {
    return "arm --port " + relay_->pty_path() + " --json " + args;
  }

  std::unique_ptr<sg::link::ArmClient> client(sg::link::ClientOptions opt = {}) const {
    auto c = std::make_unique<sg::link::ArmClient>(relay_->pty_path(), opt);
    c->connect();
    return c;
  }

  // Polls status until `pred` holds or the timeout passes; returns the last telemetry.
  template <class Pred>
  armlink_Telemetry wait_for(sg::link::ArmClient& c, Pred pred, std::chrono::milliseconds timeout) {
    armlink_Telemetry t = armlink_Telemetry_init_zero;
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (auto s = c.last_telemetry()) {
        t = *s;
        if (pred(t)) return t;
      }
      std::this_thread::sleep_for(20ms);
    }
    return t;
  }

  std::filesystem::path elf_;
  std::unique_ptr<sg::test::QemuMachine> machine_;
  std::unique_ptr<sg::test::SerialRelay> relay_;
  std::optional<armlink_HelloReply> banner_;
};

TEST_F(FirmwareOnQemu, ReadyBannerAfterReset) {
  EXPECT_EQ(banner_->protocol_version, uint32_t(armlink_ProtocolVersion_PROTOCOL_VERSION_CURRENT));
  EXPECT_EQ(banner_->joint_count, 6u);
  EXPECT_GT(std::string(banner_->firmware_build).size(), 0u);
  EXPECT_EQ(banner_->last_fault, 0u) << "a clean power-on must report no fault";
  EXPECT_GT(banner_->max_payload, 0u);
}

TEST_F(FirmwareOnQemu, HandshakeAndStatusThroughTheCli) {
  const CliResult r = run_cli(arm("status"));
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_TRUE(r.doc.is_object()) << r.output;
  EXPECT_EQ(r.doc["controller"]["joints"], 6);
  EXPECT_EQ(r.doc["controller"]["firmware"], std::string(banner_->firmware_build));
  EXPECT_EQ(r.doc["controller"]["arm_model"], std::string(banner_->arm_model));
  EXPECT_EQ(r.doc["status"]["state"], sg::link::state_name(armlink_ArmState_STATE_IDLE));
  EXPECT_EQ(r.doc["status"]["q_cmd"].size(), 6u);
}

TEST_F(FirmwareOnQemu, JointMoveArrivesThroughTheCli) {
  const std::vector<double> target = {0.3, -0.2, 0.25, 0.1, -0.15, 0.2};
  std::string args = "move-joints";
  for (double q : target) args.append(" ").append(std::to_string(q));
  args.append(" --wait --timeout 20");
  const CliResult r = run_cli(arm(args));
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_TRUE(r.doc.contains("final")) << r.output;
  const json& fin = r.doc["final"];
  EXPECT_EQ(fin["state"], sg::link::state_name(armlink_ArmState_STATE_IDLE));
  ASSERT_EQ(fin["q_cmd"].size(), 6u);
  for (size_t i = 0; i < 6; ++i)
    EXPECT_NEAR(fin["q_cmd"][i].get<double>(), target[i], 1e-4) << "joint " << i + 1;

  // A second connection sees where the arm is now.
  const CliResult s = run_cli(arm("status"));
  ASSERT_EQ(s.status, 0) << s.output;
  for (size_t i = 0; i < 6; ++i)
    EXPECT_NEAR(s.doc["status"]["q_cmd"][i].get<double>(), target[i], 1e-4);
}

TEST_F(FirmwareOnQemu, OutOfLimitMoveIsRefusedWithAReason) {
  const CliResult r = run_cli(arm("move-joints 0 0 0 0 0 100"));
  EXPECT_NE(r.status, 0) << r.output;
  ASSERT_TRUE(r.doc.is_object()) << r.output;
  EXPECT_EQ(r.doc["ok"], false);
  EXPECT_EQ(r.doc["reason"], sg::link::nack_name(armlink_NackReason_NACK_OUT_OF_LIMITS));
}

TEST_F(FirmwareOnQemu, ConfigGetReturnsTheActiveConfiguration) {
  const CliResult r = run_cli(arm("config get"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.doc["config"]["arm_model"], std::string(banner_->arm_model));
  EXPECT_EQ(r.doc["config"]["joints"].size(), 6u);
}

TEST_F(FirmwareOnQemu, TelemetryStreamsDuringAMove) {
  auto c = client();
  int moving = 0;
  c->on_telemetry(
      [&](const armlink_Telemetry& t) { moving += t.state == armlink_ArmState_STATE_MOVING; });
  ASSERT_TRUE(c->move_joints({0.5, 0.4, -0.3, 0.2, 0.1, -0.2}).ok);
  const auto fin = c->wait_idle(20s);
  ASSERT_TRUE(fin.has_value());
  EXPECT_EQ(fin->state, armlink_ArmState_STATE_IDLE);
  EXPECT_GT(moving, 3) << "telemetry must stream while the arm moves";
  EXPECT_NEAR(fin->q_cmd[0], 0.5f, 1e-4f);
}

TEST_F(FirmwareOnQemu, StopDeceleratesShortOfTheTarget) {
  auto c = client();
  ASSERT_TRUE(c->move_joints({2.0, 0, 0, 0, 0, 0}, 0.3f).ok);
  const auto moving = wait_for(
      *c, [](const armlink_Telemetry& t) { return t.q_cmd[0] > 0.1f; }, 10s);
  ASSERT_GT(moving.q_cmd[0], 0.1f);
  ASSERT_TRUE(c->stop().ok);
  const auto rest = wait_for(
      *c, [](const armlink_Telemetry& t) { return t.state == armlink_ArmState_STATE_STOPPED; },
      10s);
  EXPECT_EQ(rest.state, armlink_ArmState_STATE_STOPPED);
  EXPECT_LT(rest.q_cmd[0], 1.9f) << "a stop must not run on to the target";
  EXPECT_GE(rest.q_cmd[0], moving.q_cmd[0])
      << "a controlled stop decelerates forward, it does not jump back";
}

TEST_F(FirmwareOnQemu, EmergencyStopHoldsAndRefusesMotionUntilReset) {
  auto c = client();
  ASSERT_TRUE(c->move_joints({0, 1.5, 0, 0, 0, 0}, 0.3f).ok);
  wait_for(
      *c, [](const armlink_Telemetry& t) { return t.q_cmd[1] > 0.1f; }, 10s);
  ASSERT_TRUE(c->estop().ok);
  const auto held = wait_for(
      *c, [](const armlink_Telemetry& t) { return t.state == armlink_ArmState_STATE_ESTOP; }, 5s);
  ASSERT_EQ(held.state, armlink_ArmState_STATE_ESTOP);
  std::this_thread::sleep_for(300ms);
  const auto later = c->status();
  ASSERT_TRUE(later.has_value());
  EXPECT_EQ(later->state, armlink_ArmState_STATE_ESTOP);
  EXPECT_FLOAT_EQ(later->q_cmd[1], held.q_cmd[1]) << "outputs must be held where they were";
  const sg::link::Result refused = c->move_joints({0, 0, 0, 0, 0, 0});
  EXPECT_FALSE(refused.ok);
  EXPECT_EQ(refused.reason, armlink_NackReason_NACK_BAD_STATE);
  ASSERT_TRUE(c->reset().ok);
  const auto after = c->status();
  ASSERT_TRUE(after.has_value());
  EXPECT_EQ(after->state, armlink_ArmState_STATE_IDLE);
  EXPECT_TRUE(c->move_joints({0, 0, 0, 0, 0, 0}).ok);
}

TEST_F(FirmwareOnQemu, HostSilenceStopsTheArm) {
  sg::link::ClientOptions opt;
  opt.watchdog_ms = 300;
  opt.mcu_silence_ms = 5000;
  auto c = client(opt);
  ASSERT_TRUE(c->move_joints({0, 0, 2.0, 0, 0, 0}, 0.3f).ok);
  wait_for(
      *c, [](const armlink_Telemetry& t) { return t.q_cmd[2] > 0.1f; }, 10s);
  relay_->mute_host(true);  // the host falls silent; the MCU still talks
  const auto stopped = wait_for(
      *c, [](const armlink_Telemetry& t) { return t.state == armlink_ArmState_STATE_STOPPED; },
      10s);
  EXPECT_EQ(stopped.state, armlink_ArmState_STATE_STOPPED);
  EXPECT_EQ(stopped.fault, armlink_FaultCode_FAULT_HOST_TIMEOUT);
  EXPECT_LT(stopped.q_cmd[2], 1.9f);
  EXPECT_GT(relay_->stats().muted, 0u);
}

TEST_F(FirmwareOnQemu, HostKilledMidMoveTheArmStopsOnItsOwn) {
  // A real host process, killed without a word in the middle of a slow move.
  sg::test::ChildProcess host({sg::test::bin_path("stereograsp").string(), "arm", "--port",
                               relay_->pty_path(), "move-joints", "2.0", "0", "0", "0", "0", "0",
                               "--speed", "0.2", "--wait"});
  ASSERT_NE(host.read_line(10s).find("connected"), std::string::npos);
  std::this_thread::sleep_for(500ms);
  const double killed_at = relay_->elapsed_s();
  host.signal(SIGKILL);
  host.wait();
  // Telemetry keeps flowing to the (now unread) line; look for the stop after the kill.
  const sg::test::SerialRelay::Seen* stop = nullptr;
  std::vector<sg::test::SerialRelay::Seen> log;
  for (int i = 0; i < 100 && stop == nullptr; ++i) {
    std::this_thread::sleep_for(50ms);
    log = relay_->telemetry_log();
    for (const auto& s : log)
      if (s.t_s > killed_at && s.telemetry.state == armlink_ArmState_STATE_STOPPED) {
        stop = &s;
        break;
      }
  }
  ASSERT_NE(stop, nullptr) << "the arm never stopped after its host died";
  EXPECT_EQ(stop->telemetry.fault, armlink_FaultCode_FAULT_HOST_TIMEOUT);
  bool moving_after_kill = false;
  for (const auto& s : log)
    moving_after_kill |= s.t_s > killed_at && s.telemetry.state == armlink_ArmState_STATE_MOVING;
  EXPECT_TRUE(moving_after_kill) << "the arm was still moving when the host died";
  EXPECT_LT(stop->telemetry.q_cmd[0], 1.0f) << "it did not keep going to the target";
}

TEST_F(FirmwareOnQemu, NoisyLineNeverExecutesACorruptOrDuplicateCommand) {
  relay_->set_faults({.drop = 0.002, .flip = 0.002, .garbage = 0.002});
  sg::link::ClientOptions opt;
  opt.max_tries = 40;
  auto c = client(opt);
  const std::vector<std::vector<float>> moves = {
      {0.1f, 0, 0, 0, 0, 0},           {0.1f, 0.2f, 0, 0, 0, 0},
      {0, 0.2f, 0.3f, 0, 0, 0},        {0, 0, 0.3f, 0.1f, 0, 0},
      {0.2f, -0.1f, 0.1f, 0, 0.2f, 0}, {-0.1f, 0.1f, 0.2f, 0.1f, 0, 0.3f}};
  for (const auto& q : moves) {
    const sg::link::Result r = c->move_joints(q);
    ASSERT_TRUE(r.ok) << r.error_text();
    ASSERT_TRUE(c->wait_idle(20s).has_value());
  }
  relay_->set_faults({});
  const auto t = c->status();
  ASSERT_TRUE(t.has_value());
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(t->q_cmd[i], moves.back()[size_t(i)], 1e-4f) << "joint " << i + 1;
  EXPECT_EQ(t->executed, c->commands_sent()) << "every command executed exactly once";
  EXPECT_EQ(t->command_digest, c->command_digest()) << "and uncorrupted";
  const sg::test::RelayStats s = relay_->stats();
  EXPECT_GT(s.dropped + s.flipped + s.inserted, 0u)
      << "the relay must actually have injected faults";
}

}  // namespace
