#include "daemon/emulator_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <thread>

namespace sg::daemon {

std::string sibling_executable(const std::string& name) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return name;
  return (self.parent_path() / name).string();
}

EmulatorProcess::EmulatorProcess(const std::string& program, const std::vector<std::string>& args) {
  if (access(program.c_str(), X_OK) != 0)
    throw std::runtime_error(program + ": firmware emulator not found (build target armfw-emu)");
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("armfw-emu: pipe failed");
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("armfw-emu: fork failed");
  if (pid_ == 0) {
    dup2(fds[1], STDOUT_FILENO);
    close(fds[0]);
    close(fds[1]);
    std::vector<std::string> a{program};
    a.insert(a.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    execv(program.c_str(), argv.data());
    _exit(127);
  }
  close(fds[1]);
  out_fd_ = fds[0];
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  std::string line;
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{out_fd_, POLLIN, 0};
    if (poll(&p, 1, 100) <= 0) continue;
    char c;
    const ssize_t n = read(out_fd_, &c, 1);
    if (n <= 0) break;
    if (c == '\n') {
      port_ = line;
      return;
    }
    line += c;
  }
  end();
  throw std::runtime_error(program + ": printed no pty path");
}

EmulatorProcess::~EmulatorProcess() {
  end();
}

void EmulatorProcess::end() {
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    int st = 0;
    for (int i = 0; i < 100; ++i) {
      if (waitpid(pid_, &st, WNOHANG) == pid_) {
        pid_ = -1;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &st, 0);
    }
    pid_ = -1;
  }
  if (out_fd_ >= 0) close(out_fd_);
  out_fd_ = -1;
}

}  // namespace sg::daemon
