// armfw-bench: what the core costs on the Cortex-M4, measured by running it (tools/mcu-cost).
//
// SysTick free-runs on the processor clock and times each operation. On a real board a tick is
// a CPU cycle. Under QEMU with -icount shift=0 guest time advances 1 ns per instruction; a
// calibration loop of known length turns ticks into instructions. Output (semihosting), one
// line per operation:
//   cost <name> reps=<n> mean=<instructions> max=<instructions> mean_ticks=<SysTick ticks>
// (on silicon mean_ticks are CPU cycles; the instruction figures are only meaningful under QEMU)
//   check <name> <value>            accuracy measured on the MCU (float): FK(IK) position error
// then the exit status 0.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <new>

#include "armlink.pb.h"
#include "board/stm32f4/clock.hpp"
#include "board/stm32f4/registers.hpp"
#include "board/stm32f4/ring_buffer.hpp"
#include "board/stm32f4/semihost.hpp"
#include "board/stm32f4/usart.hpp"
#include "codec/frame.hpp"
#include "codec/packet.hpp"
#include "core/arm_config.hpp"
#include "core/firmware.hpp"
#include "core/kinematics/arm_model.hpp"
#include "core/kinematics/inverse.hpp"
#include "core/motion/joint_trajectory.hpp"

extern "C" uint32_t __stack_limit, __stack_top;

namespace {

// Stack high-water mark: paint the unused stack, later find the deepest word overwritten.
constexpr uint32_t kPaint = 0xA5A5A5A5u;
__attribute__((noinline)) void paint_stack() {
  uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (uint32_t* p = &__stack_limit; p < sp - 16; ++p) *p = kPaint;
}
uint32_t stack_used_bytes() {
  const uint32_t* p = &__stack_limit;
  while (p < &__stack_top && *p == kPaint) ++p;
  return uint32_t(reinterpret_cast<uintptr_t>(&__stack_top) - reinterpret_cast<uintptr_t>(p));
}

using namespace armfw::board;  // stm32:: registers
using armfw::board::semihost::exit_with;
using armfw::board::semihost::put;

// A memory barrier on each side keeps the timed work between the two SysTick reads.
inline uint32_t now() {
  asm volatile("" ::: "memory");
  const uint32_t v = stm32::SysTick()->VAL;
  asm volatile("" ::: "memory");
  return v;
}
inline uint32_t elapsed(uint32_t t0, uint32_t t1) {
  return (t0 - t1) & 0xFFFFFFu;
}  // counts down

// Ticks -> instructions (QEMU icount) or cycles (silicon): scaled by the calibration.
uint64_t g_cal_instr = 1, g_cal_ticks = 1;
uint32_t g_overhead = 0;
uint32_t to_instr(uint64_t ticks) {
  return uint32_t((ticks * g_cal_instr + g_cal_ticks / 2) / g_cal_ticks);
}

__attribute__((noinline)) void spin(uint32_t n) {  // exactly 2 instructions per iteration
  asm volatile(
      "1: subs %0, %0, #1\n"
      "   bne 1b\n"
      : "+r"(n)::"cc");
}

void calibrate() {
  stm32::SysTick()->CTRL = 0;
  stm32::SysTick()->LOAD = 0xFFFFFFu;
  stm32::SysTick()->VAL = 0;
  stm32::SysTick()->CTRL = stm32::SysTick_CTRL_CLKSOURCE | stm32::SysTick_CTRL_ENABLE;
  constexpr uint32_t kIter = 2'000'000;
  const uint32_t t0 = now();
  spin(kIter);
  const uint32_t t1 = now();
  g_cal_instr = 2ull * kIter;
  g_cal_ticks = elapsed(t0, t1);
  uint32_t best = 0xFFFFFFu;
  for (int i = 0; i < 16; ++i) {
    const uint32_t a = now();
    const uint32_t b = now();
    if (elapsed(a, b) < best) best = elapsed(a, b);
  }
  g_overhead = best;
}

struct Stat {
  uint64_t sum = 0;
  uint32_t max = 0, n = 0;
  void add(uint32_t ticks) {
    ticks = ticks > g_overhead ? ticks - g_overhead : 0;
    sum += ticks;
    if (ticks > max) max = ticks;
    ++n;
  }
};

void report(const char* name, const Stat& s) {
  char line[128];
  std::snprintf(line, sizeof line, "cost %s reps=%u mean=%u max=%u mean_ticks=%u\n", name,
                unsigned(s.n), unsigned(to_instr(s.n ? s.sum / s.n : 0)), unsigned(to_instr(s.max)),
                unsigned(s.n ? s.sum / s.n : 0));
  put(line);
}

void report_value(const char* name, float v) {
  char line[96];
  std::snprintf(line, sizeof line, "check %s %.7f\n", name, double(v));
  put(line);
}

// Joint configurations spread over the desktop arm's workspace (rad).
constexpr int kPoses = 24;
void test_q(int k, float q[armfw::kMaxJoints]) {
  for (int i = 0; i < armfw::kMaxJoints; ++i)
    q[i] = 0.9f * std::sin(0.7f * float(k + 1) * float(i + 1) + 0.3f * float(k));
}

template <class T>
void bench_ik(const armfw::ArmConfig& cfg, const char* solve_name, const char* best_name,
              const char* branch_name, float* max_residual) {
  armfw::ArmModel<T> m;
  m.load(cfg);
  Stat solve, both, branch;
  T worst = 0;
  static armfw::IkSolution<T> sol[armfw::kMaxIkSolutions];
  for (int k = 0; k < kPoses; ++k) {
    float qf[armfw::kMaxJoints];
    test_q(k, qf);
    T q[armfw::kMaxJoints], seed[armfw::kMaxJoints];
    for (int i = 0; i < armfw::kMaxJoints; ++i) {
      q[i] = T(qf[i]);
      seed[i] = T(qf[i]) + T(0.05);
    }
    const armfw::Transform<T> target = armfw::fk_tcp(m, q);
    armfw::IkStatus st;
    uint32_t t0 = now();
    int n = armfw::solve_ik(m, target, seed, sol, &st);
    uint32_t t1 = now();
    solve.add(elapsed(t0, t1));
    t0 = now();
    n = armfw::solve_ik(m, target, seed, sol, &st);
    const int best = armfw::best_solution(m, sol, n, seed);
    t1 = now();
    both.add(elapsed(t0, t1));
    asm volatile("" ::"r"(best) : "memory");
    if (best >= 0) {  // the one branch a Cartesian line solves per tick, and its choice
      static armfw::IkSolution<T> one[armfw::kMaxIkSolutions];
      const uint8_t mask = uint8_t(1u << sol[best].branch);
      t0 = now();
      const int n1 = armfw::solve_ik(m, target, seed, one, &st, mask);
      const int b1 = armfw::best_solution(m, one, n1, seed);
      t1 = now();
      branch.add(elapsed(t0, t1));
      asm volatile("" ::"r"(b1) : "memory");
    }
    for (int s = 0; s < n; ++s) {  // FK of every branch lands on the target
      const armfw::Transform<T> back = armfw::fk_tcp(m, sol[s].q);
      const T d = armfw::norm(back.p - target.p);
      if (d > worst) worst = d;
    }
  }
  report(solve_name, solve);
  report(best_name, both);
  if (branch_name) report(branch_name, branch);
  if (max_residual) *max_residual = float(worst);
}

void bench_trajectory(const armfw::ArmConfig& cfg) {
  armfw::JointLimits<float> lim[armfw::kMaxJoints];
  float q0[armfw::kMaxJoints], q1[armfw::kMaxJoints];
  for (int i = 0; i < armfw::kMaxJoints; ++i) {
    lim[i].v_max = cfg.joints[i].v_max;
    lim[i].a_max = cfg.joints[i].a_max;
    lim[i].j_max = cfg.joints[i].j_max;
    q0[i] = 0.0f;
    q1[i] = 0.2f * float(i + 1) - 0.5f;
  }
  static armfw::JointTrajectory<float> tr;
  Stat plan, sample;
  for (int k = 0; k < 16; ++k) {
    q1[k % armfw::kMaxJoints] += 0.05f;
    const uint32_t t0 = now();
    const bool ok = tr.plan(armfw::kMaxJoints, q0, nullptr, nullptr, q1, lim, 1.0f);
    const uint32_t t1 = now();
    plan.add(elapsed(t0, t1));
    asm volatile("" ::"r"(ok) : "memory");
  }
  float q[armfw::kMaxJoints], v[armfw::kMaxJoints], a[armfw::kMaxJoints];
  const float T = tr.duration();
  for (int k = 0; k < 200; ++k) {
    const float t = T * float(k) / 199.0f;
    const uint32_t t0 = now();
    tr.sample(t, q, v, a);
    const uint32_t t1 = now();
    sample.add(elapsed(t0, t1));
  }
  asm volatile("" ::"r"(q), "r"(v), "r"(a) : "memory");
  report("trajectory_plan_6_joints", plan);
  report("trajectory_sample_6_joints", sample);
}

// The libm calls the IK is built from (newlib, single precision), for attribution, and the
// IK's own atan2 (core/kinematics/inverse.hpp) that replaces libm's there.
void bench_libm() {
  Stat at2, ik2, sc, sq;
  volatile float sink = 0;
  for (int k = 0; k < 100; ++k) {
    float x = 0.37f * float(k) - 18.0f, y = 0.11f * float(k) + 0.5f, r;
    // Register barriers: the argument is made after the first read, the result used before the
    // second.
    uint32_t t0 = now();
    asm volatile("" : "+t"(x), "+t"(y));
    r = std::atan2(y, x);
    asm volatile("" ::"t"(r));
    at2.add(elapsed(t0, now()));
    sink = r;
    t0 = now();
    asm volatile("" : "+t"(x), "+t"(y));
    r = armfw::detail::ik_atan2(y, x);
    asm volatile("" ::"t"(r));
    ik2.add(elapsed(t0, now()));
    sink = r;
    t0 = now();
    asm volatile("" : "+t"(x));
    r = std::sin(x) + std::cos(x);
    asm volatile("" ::"t"(r));
    sc.add(elapsed(t0, now()));
    sink = r;
    t0 = now();
    asm volatile("" : "+t"(y));
    r = std::sqrt(y);
    asm volatile("" ::"t"(r));
    sq.add(elapsed(t0, now()));
    sink = r;
  }
  (void)sink;
  report("libm_atan2f", at2);
  report("ik_atan2", ik2);
  report("libm_sinf_plus_cosf", sc);
  report("sqrtf", sq);
}

// A board that goes nowhere: the bench drives the core directly. serial_write costs what the
// board's does (bytes into a TX ring, as usart1_write); inspect() decodes them between the timed
// ticks and keeps the last Nack, so that a refused command shows up in the output. (Decoding
// inside serial_write put a host's receive cost, ~20k instructions, into every telemetry tick.)
class NullHal final : public armfw::Hal {
 public:
  size_t serial_write(const uint8_t* data, size_t n) override {
    size_t k = 0;
    while (k < n && tx_.push(data[k])) ++k;
    return k;
  }
  void inspect() {
    for (uint8_t b; tx_.pop(b);) {
      if (!deframer_.push(b)) continue;
      if (armlink::packet_from_payload(deframer_.payload(), deframer_.size(), &p_) &&
          p_.which_body == armlink_Packet_reply_tag &&
          p_.body.reply.which_body == armlink_Reply_nack_tag)
        last_nack = p_.body.reply.body.nack;
    }
  }
  void set_servo_pulses(const float*) override {}
  armlink_Nack last_nack = armlink_Nack_init_zero;

 private:
  armfw::board::RingBuffer<armfw::board::kUsartTxRing> tx_;
  armlink::Deframer deframer_;
  armlink_Packet p_ = armlink_Packet_init_zero;
};

size_t frame_of(const armlink_Packet& p, uint8_t* out, size_t cap) {
  return armlink::packet_to_frame(p, out, cap);
}

// The host's heartbeat, fed between timed ticks so the host watchdog never stops the arm.
NullHal* g_null_hal = nullptr;
void heartbeat(armfw::Firmware& fw, uint32_t k) {
  if (g_null_hal) g_null_hal->inspect();
  if (k % 100 != 0) return;
  static uint8_t f[64];
  armlink_Packet hb = armlink_Packet_init_zero;
  hb.which_body = armlink_Packet_heartbeat_tag;
  hb.body.heartbeat.uptime_ms = k;
  fw.on_rx(f, frame_of(hb, f, sizeof f));
}

void bench_frames_and_loop() {
  static uint8_t frame[armlink::kMaxFrame];
  static armlink_Packet pk;
  pk = armlink_Packet_init_zero;
  pk.seq = 7;
  pk.which_body = armlink_Packet_command_tag;
  pk.body.command.which_body = armlink_Command_move_joints_tag;
  pk.body.command.body.move_joints.q_count = 6;
  for (int i = 0; i < 6; ++i) pk.body.command.body.move_joints.q[i] = 0.1f * float(i);
  const size_t n = frame_of(pk, frame, sizeof frame);

  static armlink::Deframer deframer;
  static armlink_Packet out;
  Stat decode;
  for (int k = 0; k < 100; ++k) {
    const uint32_t t0 = now();
    bool got = false;
    for (size_t i = 0; i < n; ++i)
      if (deframer.push(frame[i]))
        got = armlink::packet_from_payload(deframer.payload(), deframer.size(), &out);
    const uint32_t t1 = now();
    decode.add(elapsed(t0, t1));
    asm volatile("" ::"r"(got) : "memory");
  }
  report("frame_decode_move_joints", decode);

  static armlink_Packet tel;
  tel = armlink_Packet_init_zero;
  tel.which_body = armlink_Packet_reply_tag;
  tel.body.reply.which_body = armlink_Reply_telemetry_tag;
  armlink_Telemetry& t = tel.body.reply.body.telemetry;
  t.q_count = t.qd_count = t.q_cmd_count = 6;
  for (int i = 0; i < 6; ++i) t.q[i] = t.qd[i] = t.q_cmd[i] = 0.123f * float(i);
  Stat encode;
  for (int k = 0; k < 100; ++k) {
    const uint32_t t0 = now();
    const size_t m = frame_of(tel, frame, sizeof frame);
    const uint32_t t1 = now();
    encode.add(elapsed(t0, t1));
    asm volatile("" ::"r"(m) : "memory");
  }
  report("frame_encode_telemetry", encode);

  // The whole 1 kHz control tick, idle and during a joint move, as main() runs it.
  static NullHal hal;
  g_null_hal = &hal;
  alignas(armfw::Firmware) static unsigned char storage[sizeof(armfw::Firmware)];
  auto* fw = new (storage) armfw::Firmware(hal);
  fw->boot(nullptr, 0);
  pk = armlink_Packet_init_zero;
  pk.which_body = armlink_Packet_hello_tag;
  pk.body.hello.protocol_version = armlink_ProtocolVersion_PROTOCOL_VERSION_CURRENT;
  pk.body.hello.session_id = 0x1234;
  pk.body.hello.heartbeat_timeout_ms = 60000;
  fw->on_rx(frame, frame_of(pk, frame, sizeof frame));
  Stat idle, moving;
  for (int k = 0; k < 200; ++k) {
    heartbeat(*fw, uint32_t(k));
    const uint32_t t0 = now();
    fw->tick();
    idle.add(elapsed(t0, now()));
  }
  pk = armlink_Packet_init_zero;
  pk.seq = 1;
  pk.which_body = armlink_Packet_command_tag;
  pk.body.command.which_body = armlink_Command_move_joints_tag;
  pk.body.command.body.move_joints.q_count = 6;
  for (int i = 0; i < 6; ++i) pk.body.command.body.move_joints.q[i] = 0.4f - 0.1f * float(i);
  fw->on_rx(frame, frame_of(pk, frame, sizeof frame));
  for (int k = 0; k < 20000 && fw->arm().state() == armlink_ArmState_STATE_MOVING; ++k) {
    heartbeat(*fw, uint32_t(k));
    const uint32_t t0 = now();
    fw->tick();
    moving.add(elapsed(t0, now()));
  }
  report("control_tick_idle", idle);
  report("control_tick_joint_move", moving);

  // The telemetry the core sends: filling it (FK of q_cmd for the TCP pose) and framing it.
  Stat fill, encode_full;
  for (int k = 0; k < 20; ++k) {
    uint32_t t0 = now();
    fw->arm().telemetry(fw->uptime_ms(), &t);
    fill.add(elapsed(t0, now()));
    t0 = now();
    const size_t m = frame_of(tel, frame, sizeof frame);
    encode_full.add(elapsed(t0, now()));
    asm volatile("" ::"r"(m) : "memory");
  }
  report("telemetry_fill_core", fill);
  report("frame_encode_telemetry_core", encode_full);

  // A grasp: MoveToPose with approach, grip and retreat. The command itself (decode, every IK
  // and both line checks up front), then the ticks of each phase.
  armfw::ArmModel<float> model;
  model.load(fw->arm().config());
  const float qg[armfw::kMaxJoints] = {0.3f, 0.5f, -0.4f, 0.2f, 0.6f, -0.3f};
  const armfw::Transform<float> T = armfw::fk_tcp(model, qg);
  const armfw::Quat<float> o = armfw::to_quat(T.R);
  pk = armlink_Packet_init_zero;
  pk.seq = 2;
  pk.which_body = armlink_Packet_command_tag;
  pk.body.command.which_body = armlink_Command_move_to_pose_tag;
  armlink_MoveToPose& mp = pk.body.command.body.move_to_pose;
  mp.has_target = true;
  mp.target.has_position = mp.target.has_orientation = true;
  mp.target.position = {T.p.x, T.p.y, T.p.z};
  mp.target.orientation = {o.w, o.x, o.y, o.z};
  mp.approach = 0.04f;
  mp.retreat = 0.05f;
  mp.grip = true;
  const size_t fn = frame_of(pk, frame, sizeof frame);
  Stat command;
  uint32_t t0 = now();
  fw->on_rx(frame, fn);
  command.add(elapsed(t0, now()));
  hal.inspect();
  report("move_to_pose_command", command);
  // The check runs in slices from the ticks while the arm holds still (telemetry included);
  // the Ack comes from the tick that ends it.
  Stat check;
  for (uint32_t k = 0; k < 1000 && fw->arm().checking_seq() != 0; ++k) {
    heartbeat(*fw, k);
    t0 = now();
    fw->tick();
    check.add(elapsed(t0, now()));
  }
  hal.inspect();
  report("control_tick_grasp_check", check);
  if (fw->arm().state() != armlink_ArmState_STATE_MOVING) {
    char why[160];
    std::snprintf(why, sizeof why, "refused move_to_pose state=%d reason=%d detail=%s\n",
                  int(fw->arm().state()), int(hal.last_nack.reason), hal.last_nack.detail);
    put(why);
  }
  Stat phase_stat[10];
  for (int k = 0; k < 20000 && fw->arm().state() == armlink_ArmState_STATE_MOVING; ++k) {
    heartbeat(*fw, uint32_t(k));
    const int ph = int(fw->arm().phase());
    t0 = now();
    fw->tick();
    phase_stat[ph >= 0 && ph < 10 ? ph : 0].add(elapsed(t0, now()));
  }
  const char* names[10] = {nullptr,
                           nullptr,
                           "control_tick_grasp_to_pregrasp",
                           "control_tick_grasp_approach",
                           "control_tick_grasp_grip",
                           "control_tick_grasp_retreat",
                           nullptr,
                           nullptr,
                           nullptr,
                           nullptr};
  for (int ph = 0; ph < 10; ++ph)
    if (names[ph] && phase_stat[ph].n) report(names[ph], phase_stat[ph]);
}

}  // namespace

int main() {
  paint_stack();
  armfw::board::clock_init();
  calibrate();
  char line[96];
  std::snprintf(line, sizeof line, "calibration instructions=%u ticks=%u overhead_ticks=%u\n",
                unsigned(g_cal_instr), unsigned(g_cal_ticks), unsigned(g_overhead));
  put(line);
  const armfw::ArmConfig cfg = armfw::default_arm_config();
  float residual_f = 0;
  bench_ik<float>(cfg, "ik_all_branches_float", "ik_all_branches_and_choice_float",
                  "ik_one_branch_and_choice_float", &residual_f);
  bench_ik<double>(cfg, "ik_all_branches_double_softfp", "ik_all_branches_and_choice_double_softfp",
                   nullptr, nullptr);
  report_value("ik_fk_residual_max_um_float", residual_f * 1e6f);
  bench_libm();
  bench_trajectory(cfg);
  bench_frames_and_loop();
  std::snprintf(line, sizeof line, "check stack_used_bytes %u of %u\n",
                unsigned(stack_used_bytes()),
                unsigned(reinterpret_cast<uintptr_t>(&__stack_top) -
                         reinterpret_cast<uintptr_t>(&__stack_limit)));
  put(line);
  exit_with(0);
}
