// The firmware emulator as a child process: `armfw-emu` (found next to the running executable)
// started with its own pseudo-terminal, whose path it prints as its first line.
//
//   sg::daemon::EmulatorProcess emu(sg::daemon::sibling_executable("armfw-emu"));
//   ArmClient arm(emu.port());
// The destructor ends the child (SIGTERM, then SIGKILL) and reaps it.
#pragma once

#include <sys/types.h>
#include <string>
#include <vector>

namespace sg::daemon {

// `name` in the folder of the running executable (/proc/self/exe).
std::string sibling_executable(const std::string& name);

class EmulatorProcess {
 public:
  // Throws std::runtime_error when the program is missing or prints no pty path within 5 s.
  explicit EmulatorProcess(const std::string& program, const std::vector<std::string>& args = {});
  ~EmulatorProcess();
  EmulatorProcess(const EmulatorProcess&) = delete;
  EmulatorProcess& operator=(const EmulatorProcess&) = delete;

  const std::string& port() const { return port_; }
  pid_t pid() const { return pid_; }

 private:
  void end();
  pid_t pid_ = -1;
  int out_fd_ = -1;
  std::string port_;
};

}  // namespace sg::daemon
