// A real Mosquitto broker for tests (and benchmarks): on a free loopback port, a private config
// (listener on 127.0.0.1 only, anonymous clients, persistence only when asked), killed on
// destruction.
//
//   SG_REQUIRE_MOSQUITTO();                 // (gtest) skips the test, visibly, without mosquitto
//   sg::test::BrokerProcess broker;         // started
//   broker.stop(SIGTERM); broker.start();   // restarted on the same port
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "child_process.hpp"

namespace sg::test {

inline std::string mosquitto_binary() {
  for (const char* p : {"/usr/sbin/mosquitto", "/usr/bin/mosquitto", "/usr/local/sbin/mosquitto"})
    if (::access(p, X_OK) == 0) return p;
  return "";
}

inline int free_tcp_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t n = sizeof a;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) != 0) {
    ::close(fd);
    throw std::runtime_error("no free TCP port on 127.0.0.1");
  }
  ::close(fd);
  return ntohs(a.sin_port);
}

inline bool port_accepts(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<uint16_t>(port));
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

class BrokerProcess {
 public:
  // `extra`: more config lines (password_file, acl_file, ...); then allow_anonymous is false.
  explicit BrokerProcess(bool persistence = false, const std::string& extra = "")
      : port_(free_tcp_port()),
        dir_(std::filesystem::temp_directory_path() /
             ("sg-broker-" + std::to_string(::getpid()) + "-" + std::to_string(port_))) {
    std::filesystem::create_directories(dir_);
    // The broker drops root for its own user: the persistence folder must be writable by it.
    std::filesystem::permissions(dir_, std::filesystem::perms::all);
    std::ofstream(dir_ / "mosquitto.conf")
        << "listener " << port_ << " 127.0.0.1\n"
        << "allow_anonymous " << (extra.empty() ? "true" : "false") << "\n"
        << "persistence " << (persistence ? "true" : "false") << "\n"
        << "persistence_location " << dir_.string() << "/\n"
        << "log_dest stderr\n"
        << extra;
    start();
  }
  ~BrokerProcess() {
    proc_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  BrokerProcess(const BrokerProcess&) = delete;
  BrokerProcess& operator=(const BrokerProcess&) = delete;

  void start() {
    proc_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{mosquitto_binary(), "-c", (dir_ / "mosquitto.conf").string()});
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!port_accepts(port_)) {
      if (std::chrono::steady_clock::now() > until)
        throw std::runtime_error("mosquitto did not listen on port " + std::to_string(port_));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  // SIGTERM lets a broker with persistence save its sessions; SIGKILL is a crash.
  void stop(int sig = SIGKILL) {
    if (!proc_) return;
    proc_->signal(sig);
    proc_->wait(std::chrono::seconds(10));
    proc_.reset();
  }
  int port() const { return port_; }
  const std::filesystem::path& dir() const { return dir_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }

 private:
  int port_;
  std::filesystem::path dir_;
  std::unique_ptr<ChildProcess> proc_;
};

}  // namespace sg::test

#define SG_REQUIRE_MOSQUITTO()                                                                \
  do {                                                                                        \
    if (::sg::test::mosquitto_binary().empty())                                               \
      GTEST_SKIP() << "SKIPPED: the mosquitto broker is not installed (tools/setup installs " \
                      "it)";                                                                  \
  } while (0)
