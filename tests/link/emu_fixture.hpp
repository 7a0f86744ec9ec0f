// Starts armfw-emu (optionally behind sg-fault-relay) and connects a client to it.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <thread>

#include "child_process.hpp"
#include "link/arm_client.hpp"
#include "test_data.hpp"

namespace sg::test {

struct EmuRig {
  std::unique_ptr<ChildProcess> emu;
  std::unique_ptr<ChildProcess> relay;
  std::string emu_port;   // the emulator's own pty
  std::string host_port;  // what the host opens (the relay's pty when there is one)

  explicit EmuRig(const std::vector<std::string>& relay_args = {}, bool with_relay = false) {
    emu = std::make_unique<ChildProcess>(std::vector<std::string>{bin_path("armfw-emu").string()});
    emu_port = emu->read_line();
    if (emu_port.empty()) throw std::runtime_error("armfw-emu printed no pty path");
    host_port = emu_port;
    if (with_relay) {
      std::vector<std::string> a{bin_path("sg-fault-relay").string(), "--target", emu_port};
      a.insert(a.end(), relay_args.begin(), relay_args.end());
      relay = std::make_unique<ChildProcess>(a);
      host_port = relay->read_line();
      if (host_port.empty()) throw std::runtime_error("sg-fault-relay printed no pty path");
    }
  }
};

// Runs the stereograsp CLI; returns its exit status and captures stdout+stderr.
inline int run_cli(const std::string& args, std::string* output = nullptr) {
  const std::string cmd = bin_path("stereograsp").string() + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  std::string out;
  char buf[512];
  while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int st = pclose(p);
  if (output) *output = out;
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace sg::test
