// Wire codec throughput and command round-trip latency against armfw-emu.
//
//   build/host/bin/bench_link --benchmark_min_time=1
//
// Round trips run GetStatus (the largest common answer, a full Telemetry) and Stop (a bare
// Ack) through the real client over a pseudo-terminal, with the emulator pacing the line as a
// UART at 115200 and 1,000,000 baud; "pty" is the unpaced pseudo-terminal.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "child_process.hpp"
#include "codec/packet.hpp"
#include "link/arm_client.hpp"

namespace {

armlink_Packet telemetry_packet() {
  armlink_Packet p = armlink_Packet_init_zero;
  p.seq = 123456;
  p.which_body = armlink_Packet_reply_tag;
  p.body.reply.which_body = armlink_Reply_telemetry_tag;
  armlink_Telemetry& t = p.body.reply.body.telemetry;
  t.uptime_ms = 987654;
  t.state = armlink_ArmState_STATE_MOVING;
  t.phase = armlink_MotionPhase_PHASE_APPROACH;
  t.q_count = t.qd_count = t.q_cmd_count = 6;
  for (int i = 0; i < 6; ++i) t.q[i] = t.qd[i] = t.q_cmd[i] = 0.1f * float(i + 1);
  t.has_tcp = true;
  t.tcp.has_position = t.tcp.has_orientation = true;
  t.tcp.position = {0.2f, 0.01f, 0.05f};
  t.tcp.orientation = {0, 1, 0, 0};
  return p;
}

armlink_Packet move_packet() {
  armlink_Packet p = armlink_Packet_init_zero;
  p.seq = 42;
  p.which_body = armlink_Packet_command_tag;
  p.body.command.which_body = armlink_Command_move_joints_tag;
  p.body.command.body.move_joints.q_count = 6;
  for (int i = 0; i < 6; ++i) p.body.command.body.move_joints.q[i] = 0.3f;
  return p;
}

void BM_EncodeFrame(benchmark::State& st, armlink_Packet p) {
  uint8_t f[armlink::kMaxFrame];
  size_t n = 0;
  for (auto _ : st) {
    n = armlink::packet_to_frame(p, f, sizeof f);
    benchmark::DoNotOptimize(f[n / 2]);
  }
  st.SetItemsProcessed(st.iterations());
  st.counters["frame_bytes"] = double(n);
}

void BM_DeframeDecode(benchmark::State& st, armlink_Packet p) {
  uint8_t f[armlink::kMaxFrame];
  const size_t n = armlink::packet_to_frame(p, f, sizeof f);
  armlink::Deframer d;
  armlink_Packet q;
  for (auto _ : st) {
    for (size_t i = 0; i < n; ++i)
      if (d.push(f[i])) armlink::packet_from_payload(d.payload(), d.size(), &q);
    benchmark::DoNotOptimize(q.seq);
  }
  st.SetItemsProcessed(st.iterations());
}

BENCHMARK_CAPTURE(BM_EncodeFrame, telemetry, telemetry_packet());
BENCHMARK_CAPTURE(BM_EncodeFrame, move_joints, move_packet());
BENCHMARK_CAPTURE(BM_DeframeDecode, telemetry, telemetry_packet());
BENCHMARK_CAPTURE(BM_DeframeDecode, move_joints, move_packet());

struct Rig {
  std::unique_ptr<sg::test::ChildProcess> emu;
  std::unique_ptr<sg::link::ArmClient> arm;
  explicit Rig(int baud) {
    std::vector<std::string> a{std::string(SG_BIN_DIR) + "/armfw-emu"};
    if (baud > 0) {
      a.push_back("--baud");
      a.push_back(std::to_string(baud));
    }
    emu = std::make_unique<sg::test::ChildProcess>(a);
    const std::string port = emu->read_line();
    arm = std::make_unique<sg::link::ArmClient>(
        port, sg::link::ClientOptions{.baud = baud > 0 ? baud : 115200});
    arm->connect();
  }
};

void BM_RoundTrip(benchmark::State& st, bool status) {
  Rig rig(int(st.range(0)));
  for (auto _ : st) {
    if (status) {
      benchmark::DoNotOptimize(rig.arm->status());
    } else {
      benchmark::DoNotOptimize(rig.arm->stop());
    }
  }
  st.SetItemsProcessed(st.iterations());
  st.counters["retransmits"] = double(rig.arm->stats().retransmits);
}
BENCHMARK_CAPTURE(BM_RoundTrip, status, true)
    ->Arg(115200)
    ->Arg(1000000)
    ->Arg(0)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_RoundTrip, ack, false)
    ->Arg(115200)
    ->Arg(1000000)
    ->Arg(0)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
