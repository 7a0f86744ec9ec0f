// armfw-emu — the firmware core on the host. The very code that ships on the MCU runs here at
// 1 kHz against simulated servos, talking the real protocol on a pseudo-terminal.
//
//   armfw-emu                 creates a pty, prints its path as the first line of stdout
//   armfw-emu --port /dev/X   uses an existing serial device instead
//   armfw-emu --speed 5       runs emulated time 5x faster than real time (tests)
//   armfw-emu --baud 115200   paces both directions as a UART at that rate would
//   armfw-emu --config-store F  keeps the persisted configuration in file F (two flash slots,
//                             the board's store); boots with it. Default: memory only
//   armfw-emu --rx-ring 64    receive ring of 64 bytes (default 1024, the board's): bytes that
//                             do not fit are lost and reported (FAULT_RX_OVERFLOW)
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "core/config_wire.hpp"
#include "core/firmware.hpp"
#include "file_flash.hpp"
#include "line_pacer.hpp"
#include "serial_port.hpp"
#include "sim_servo.hpp"
#include "uart_rx.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

int64_t now_ns();

class EmuHal final : public armfw::Hal {
 public:
  EmuHal(armfw::emu::SerialEnd& port, armfw::emu::SimServos& servos, armfw::emu::LinePacer& tx,
         const armfw::emu::UartRx& rx, armfw::emu::FileFlash& flash)
      : port_(port), servos_(servos), tx_(tx), rx_(rx), flash_(flash) {}
  size_t serial_write(const uint8_t* data, size_t n) override {
    if (!tx_.enabled()) return port_.write_all(data, n);
    tx_.push(data, n, now_ns());
    return n;
  }
  void set_servo_pulses(const float us[armfw::kServoChannels]) override { servos_.command(us); }
  bool read_joint_positions(float q[armfw::kMaxJoints]) override {
    if (!servos_.started()) return false;
    for (int i = 0; i < armfw::kMaxJoints; ++i) q[i] = servos_.positions()[i];
    return true;
  }
  // The board's store: written, then read back (what a reset would boot with).
  bool persist_config(const uint8_t* blob, size_t n) override {
    if (!armfw::config_store_save(flash_, blob, n)) return false;
    const armfw::ConfigBlob back = armfw::config_store_load(flash_);
    return back.size == n && std::memcmp(back.data, blob, n) == 0;
  }
  uint32_t rx_overruns() override { return rx_.overruns(); }

 private:
  armfw::emu::SerialEnd& port_;
  armfw::emu::SimServos& servos_;
  armfw::emu::LinePacer& tx_;
  const armfw::emu::UartRx& rx_;
  armfw::emu::FileFlash& flash_;
};

int64_t now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

const char* state_name(armlink_ArmState s) {
  static const char* names[] = {"DISCONNECTED", "IDLE",  "MOVING", "STOPPING",
                                "STOPPED",      "FAULT", "ESTOP"};
  return (s >= 0 && s <= 6) ? names[s] : "?";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"armfw-emu — the arm firmware core on a pseudo-terminal with simulated servos"};
  std::string port;
  double speed = 1.0;
  bool log = false;
  double run_for = 0;
  int baud = 0;
  int rx_ring = 1024;
  std::string config_store;
  app.add_option("--port", port, "serial device to use instead of a new pseudo-terminal");
  app.add_option("--speed", speed, "emulated time per real time (1 = real time)")
      ->check(CLI::Range(0.1, 100.0));
  app.add_option("--baud", baud,
                 "pace the line like a UART at this baud rate (0 = as fast as the pty)")
      ->check(CLI::Range(0, 4000000));
  app.add_option("--rx-ring", rx_ring,
                 "receive ring in bytes; bytes that do not fit are lost and reported")
      ->check(CLI::Range(1, int(armfw::emu::UartRx::kMaxRing)));
  app.add_option("--config-store", config_store,
                 "file for the persisted configuration (default: memory only)");
  app.add_flag("--log", log, "log state changes to stderr");
  app.add_option("--run-for", run_for,
                 "exit after this many emulated seconds (0 = run until signalled)");
  CLI11_PARSE(app, argc, argv);

  auto serial =
      port.empty() ? armfw::emu::SerialEnd::open_pty() : armfw::emu::SerialEnd::open_device(port);
  if (!serial.ok()) {
    std::fprintf(stderr, "armfw-emu: %s\n", serial.error().c_str());
    return 1;
  }
  std::printf("%s\n", serial.path().c_str());
  std::fflush(stdout);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  static armfw::emu::SimServos servos;
  static armfw::emu::LinePacer tx_line(baud), rx_line(baud);
  static armfw::emu::UartRx uart_rx{static_cast<size_t>(rx_ring)};
  static armfw::emu::FileFlash flash(config_store);
  static EmuHal hal(serial, servos, tx_line, uart_rx, flash);
  static armfw::Firmware fw(hal);
  // The stored configuration, as the board boots with it (invalid or none: the defaults).
  static armfw::ArmConfig stored;
  const armfw::ConfigBlob blob = armfw::config_store_load(flash);
  const bool have = blob.data && armfw::config_from_blob(blob.data, blob.size, &stored);
  servos.configure(have && armfw::validate(stored).ok ? stored : fw.arm().config());
  fw.boot(have ? &stored : nullptr, 0);
  servos.configure(fw.arm().config());

  const int64_t period_ns = int64_t(1e6 / speed);
  int64_t next = now_ns();
  uint8_t buf[512];
  // Everything read from the port passes the RX pacer and the receive ring; everything
  // written, the TX pacer.
  uint8_t ring_out[512];
  auto receive = [&](const uint8_t* data, size_t n) {
    uart_rx.receive(data, n);
    for (size_t k; (k = uart_rx.drain(ring_out, sizeof ring_out)) > 0;) fw.on_rx(ring_out, k);
  };
  auto pump = [&] {
    for (size_t n; (n = serial.read_some(buf, sizeof buf)) > 0;) {
      if (!rx_line.enabled()) {
        receive(buf, n);
      } else {
        rx_line.push(buf, n, now_ns());
      }
    }
    if (rx_line.enabled()) {
      for (size_t n; (n = rx_line.pop(now_ns(), buf, sizeof buf)) > 0;) receive(buf, n);
      for (size_t n; (n = tx_line.pop(now_ns(), buf, sizeof buf)) > 0;) serial.write_all(buf, n);
    }
  };
  armlink_ArmState last_state = fw.arm().state();
  const uint64_t max_ticks = run_for > 0 ? uint64_t(run_for * 1000.0) : 0;
  for (uint64_t ticks = 0; !g_stop && (max_ticks == 0 || ticks < max_ticks); ++ticks) {
    // Drain the line, then one control period: what the MCU's main loop and SysTick do.
    pump();
    fw.tick();
    servos.configure(fw.arm().config());
    servos.step(0.001f);
    if (log && fw.arm().state() != last_state) {
      std::fprintf(stderr, "armfw-emu: t=%.3f s state %s -> %s\n", fw.uptime_ms() / 1000.0,
                   state_name(last_state), state_name(fw.arm().state()));
      last_state = fw.arm().state();
    }
    next += period_ns;
    int64_t wait = next - now_ns();
    while (wait > 0 && !g_stop) {
      serial.wait_readable(int(wait / 1000 < 200 || !rx_line.enabled() ? wait / 1000 : 200));
      pump();
      wait = next - now_ns();
    }
    if (wait < -50 * period_ns) next = now_ns();  // fell far behind (debugger, load): resync
  }
  return 0;
}
