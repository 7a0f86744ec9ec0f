// The real firmware binary on QEMU's netduinoplus2 (STM32F405) for tests.
//
//   auto elf = sg::test::firmware_elf("armfw.elf");          // $SG_FIRMWARE_ELF or the build's
//   sg::test::QemuMachine m(elf);                             // USART1 on a unix socket
//   sg::test::SerialRelay relay(m.serial_fd());               // ... relayed to a fresh pty
//   auto banner = relay.wait_ready(5s);                       // the READY HelloReply
//   run "stereograsp arm --port " + relay.pty_path() + " status"
//
// QEMU waits (server=on,wait=on) until the test connects to the socket, so no byte the firmware
// sends after reset is lost. The relay can drop and corrupt bytes and mute the host.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "armlink.pb.h"

namespace sg::test {

// $SG_FIRMWARE_ELF's folder (or the configured default's) joined with `name`.
std::filesystem::path firmware_elf(const std::string& name);

// Empty when qemu-system-arm is on PATH, else a message for GTEST_SKIP.
std::string qemu_missing();

// Empty when QEMU and the firmware ELF `name` are there (elf set to its path), else a message
// for GTEST_SKIP naming what is missing.
std::string guest_missing(const std::string& name, std::filesystem::path& elf);

class QemuMachine {
 public:
  // Starts qemu-system-arm -M netduinoplus2 -kernel elf with USART1 on a unix socket and
  // connects to it (which starts the guest). Throws std::runtime_error on failure.
  explicit QemuMachine(const std::filesystem::path& elf,
                       const std::vector<std::string>& extra_args = {});
  ~QemuMachine();
  QemuMachine(const QemuMachine&) = delete;
  QemuMachine& operator=(const QemuMachine&) = delete;

  int serial_fd() const { return sock_; }
  bool running();
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int sock_ = -1;
  std::filesystem::path dir_;
};

// Runs a semihosting QEMU guest to its exit; returns the exit status and everything it printed.
struct GuestRun {
  int status = -1;  // exit code, -1 when it did not exit within the timeout
  std::string output;
};
// extra: more qemu arguments, e.g. {"-icount", "shift=0,align=off,sleep=off"} for the
// deterministic instruction counts of tools/mcu-cost.
GuestRun run_semihosting_guest(const std::filesystem::path& elf, std::chrono::seconds timeout,
                               const std::vector<std::string>& extra = {});

struct LineFaults {
  double drop = 0;     // probability that a byte is dropped
  double flip = 0;     // probability that a byte gets one bit flipped
  double garbage = 0;  // probability that a random byte is inserted before a byte
};

struct RelayStats {
  uint64_t to_mcu = 0, to_host = 0, dropped = 0, flipped = 0, inserted = 0, muted = 0;
  uint64_t ready_banners = 0;
};

class SerialRelay {
 public:
  explicit SerialRelay(int mcu_fd, uint32_t seed = 1);
  ~SerialRelay();
  SerialRelay(const SerialRelay&) = delete;
  SerialRelay& operator=(const SerialRelay&) = delete;

  const std::string& pty_path() const { return pty_path_; }

  // Waits for a READY banner (HelloReply with session_id 0) from the MCU.
  std::optional<armlink_HelloReply> wait_ready(std::chrono::milliseconds timeout);

  // Every Telemetry that passed MCU -> host (also while no client holds the pty), with the
  // time since the relay started, in seconds.
  struct Seen {
    double t_s;
    armlink_Telemetry telemetry;
  };
  std::vector<Seen> telemetry_log() const;
  double elapsed_s() const;

  void set_faults(const LineFaults& f);  // both directions
  void mute_host(bool on);  // host -> MCU bytes are swallowed (the host "falls silent")
  RelayStats stats() const;

 private:
  void loop();
  void forward(const uint8_t* data, size_t n, bool to_mcu);

  int mcu_fd_;
  int master_ = -1;
  std::string pty_path_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> mute_{false};
  mutable std::mutex mu_;
  std::condition_variable cv_;
  LineFaults faults_;
  RelayStats stats_;
  std::optional<armlink_HelloReply> last_banner_;
  std::vector<Seen> telemetry_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  std::mt19937 rng_;
};

}  // namespace sg::test
