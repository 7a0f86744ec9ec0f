#include "qemu_machine.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "codec/frame.hpp"
#include "codec/packet.hpp"

namespace sg::test {

std::filesystem::path firmware_elf(const std::string& name) {
  std::filesystem::path main_elf = SG_FIRMWARE_ELF_DEFAULT;
  if (const char* e = std::getenv("SG_FIRMWARE_ELF"); e && *e) main_elf = e;
  return main_elf.parent_path() / name;
}

std::string qemu_missing() {
  if (std::system("command -v qemu-system-arm >/dev/null 2>&1") == 0) return {};
  return "SKIPPED: qemu-system-arm not found on PATH (tools/setup installs it)";
}

std::string guest_missing(const std::string& name, std::filesystem::path& elf) {
  if (std::string why = qemu_missing(); !why.empty()) return why;
  elf = firmware_elf(name);
  if (std::filesystem::exists(elf)) return {};
  return "SKIPPED: firmware ELF not found at " + elf.string() +
         " (build the stm32f4 preset, or set SG_FIRMWARE_ELF)";
}

namespace {

std::filesystem::path make_temp_dir() {
  std::string tmpl = (std::filesystem::temp_directory_path() / "sg-qemu-XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr)
    throw std::runtime_error("mkdtemp failed: " + std::string(std::strerror(errno)));
  return tmpl;
}

pid_t spawn(const std::vector<std::string>& argv, int stdout_fd) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_RDWR);
    ::dup2(devnull, 0);
    ::dup2(stdout_fd >= 0 ? stdout_fd : devnull, 1);
    ::dup2(stdout_fd >= 0 ? stdout_fd : devnull, 2);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  if (pid < 0) throw std::runtime_error("fork failed: " + std::string(std::strerror(errno)));
  return pid;
}

std::vector<std::string> base_args(const std::filesystem::path& elf) {
  return {"qemu-system-arm", "-M",   "netduinoplus2", "-display",  "none",
          "-monitor",        "none", "-kernel",       elf.string()};
}

}  // namespace

QemuMachine::QemuMachine(const std::filesystem::path& elf,
                         const std::vector<std::string>& extra_args) {
  if (!std::filesystem::exists(elf))
    throw std::runtime_error("firmware not found: " + elf.string());
  dir_ = make_temp_dir();
  const std::string sock_path = (dir_ / "usart1.sock").string();
  std::vector<std::string> argv = base_args(elf);
  for (const std::string& a :
       {std::string("-chardev"), "socket,id=usart1,path=" + sock_path + ",server=on,wait=on",
        std::string("-serial"), std::string("chardev:usart1")})
    argv.push_back(a);
  argv.insert(argv.end(), extra_args.begin(), extra_args.end());
  pid_ = spawn(argv, -1);

  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, sock_path.c_str(), sizeof addr.sun_path - 1);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    sock_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (::connect(sock_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) return;
    ::close(sock_);
    sock_ = -1;
    if (!running())
      throw std::runtime_error("qemu-system-arm exited before opening its serial socket");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  throw std::runtime_error("qemu-system-arm did not open its serial socket within 20 s");
}

QemuMachine::~QemuMachine() {
  if (sock_ >= 0) ::close(sock_);
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    int st = 0;
    for (int i = 0; i < 100 && ::waitpid(pid_, &st, WNOHANG) == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (::waitpid(pid_, &st, WNOHANG) == 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &st, 0);
    }
  }
  std::error_code ec;
  std::filesystem::remove_all(dir_, ec);
}

bool QemuMachine::running() {
  if (pid_ <= 0) return false;
  int st = 0;
  if (::waitpid(pid_, &st, WNOHANG) == pid_) {
    pid_ = -1;
    return false;
  }
  return true;
}

GuestRun run_semihosting_guest(const std::filesystem::path& elf, std::chrono::seconds timeout,
                               const std::vector<std::string>& extra) {
  GuestRun r;
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  std::vector<std::string> argv = base_args(elf);
  for (const char* a : {"-serial", "null", "-semihosting-config", "enable=on,target=native"})
    argv.push_back(a);
  argv.insert(argv.end(), extra.begin(), extra.end());
  const pid_t pid = spawn(argv, fds[1]);
  ::close(fds[1]);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  char buf[512];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    pollfd p{fds[0], POLLIN, 0};
    if (::poll(&p, 1, int(left.count())) <= 0) break;
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n <= 0) break;
    r.output.append(buf, size_t(n));
  }
  ::close(fds[0]);
  int st = 0;
  pid_t done = 0;
  for (int i = 0; i < 250 && (done = ::waitpid(pid, &st, WNOHANG)) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // EOF comes just before the exit
  if (done == 0) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &st, 0);
    return r;
  }
  if (WIFEXITED(st)) r.status = WEXITSTATUS(st);
  return r;
}

// ---- relay ---------------------------------------------------------------------------------

SerialRelay::SerialRelay(int mcu_fd, uint32_t seed) : mcu_fd_(mcu_fd), rng_(seed) {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0)
    throw std::runtime_error("cannot create a pseudo-terminal: " +
                             std::string(std::strerror(errno)));
  pty_path_ = ::ptsname(master_);
  // Raw from the start, so that nothing the relay writes is echoed back before a client
  // configures the port.
  const int slave = ::open(pty_path_.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (slave >= 0) {
    termios t{};
    ::tcgetattr(slave, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(slave, TCSANOW, &t);
    ::close(slave);
  }
  ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
  thread_ = std::thread([this] { loop(); });
}

SerialRelay::~SerialRelay() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (master_ >= 0) ::close(master_);
}

void SerialRelay::set_faults(const LineFaults& f) {
  std::lock_guard<std::mutex> lk(mu_);
  faults_ = f;
}

void SerialRelay::mute_host(bool on) {
  mute_ = on;
}

RelayStats SerialRelay::stats() const {
  std::lock_guard<std::mutex> lk(mu_);
  return stats_;
}

std::vector<SerialRelay::Seen> SerialRelay::telemetry_log() const {
  std::lock_guard<std::mutex> lk(mu_);
  return telemetry_;
}

double SerialRelay::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

std::optional<armlink_HelloReply> SerialRelay::wait_ready(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lk(mu_);
  cv_.wait_for(lk, timeout, [&] { return last_banner_.has_value(); });
  return last_banner_;
}

void SerialRelay::forward(const uint8_t* data, size_t n, bool to_mcu) {
  std::vector<uint8_t> out;
  out.reserve(n + 8);
  {
    std::lock_guard<std::mutex> lk(mu_);
    std::uniform_real_distribution<double> u(0, 1);
    for (size_t i = 0; i < n; ++i) {
      uint8_t b = data[i];
      if (to_mcu && mute_) {
        ++stats_.muted;
        continue;
      }
      if (faults_.garbage > 0 && u(rng_) < faults_.garbage) {
        out.push_back(uint8_t(rng_()));
        ++stats_.inserted;
      }
      if (faults_.drop > 0 && u(rng_) < faults_.drop) {
        ++stats_.dropped;
        continue;
      }
      if (faults_.flip > 0 && u(rng_) < faults_.flip) {
        b ^= uint8_t(1u << (rng_() % 8));
        ++stats_.flipped;
      }
      out.push_back(b);
    }
    (to_mcu ? stats_.to_mcu : stats_.to_host) += out.size();
  }
  const int fd = to_mcu ? mcu_fd_ : master_;
  size_t off = 0;
  for (int tries = 0; off < out.size() && tries < 200; ++tries) {
    const ssize_t w = ::write(fd, out.data() + off, out.size() - off);
    if (w > 0) {
      off += size_t(w);
    } else if (w < 0 && errno != EAGAIN && errno != EINTR) {
      return;  // no reader on the pty: the line is unplugged, bytes fall on the floor
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
}

void SerialRelay::loop() {
  armlink::Deframer banner_watch;
  std::array<uint8_t, 1024> buf;
  while (!stop_) {
    pollfd p[2] = {{mcu_fd_, POLLIN, 0}, {master_, POLLIN, 0}};
    if (::poll(p, 2, 20) < 0 && errno != EINTR) return;
    if (p[0].revents & (POLLIN | POLLHUP)) {
      const ssize_t n = ::read(mcu_fd_, buf.data(), buf.size());
      if (n <= 0) return;  // QEMU went away
      for (ssize_t i = 0; i < n; ++i) {
        if (!banner_watch.push(buf[size_t(i)])) continue;
        armlink_Packet pk = armlink_Packet_init_zero;
        if (!armlink::packet_from_payload(banner_watch.payload(), banner_watch.size(), &pk))
          continue;
        std::lock_guard<std::mutex> lk(mu_);
        if (pk.which_body == armlink_Packet_hello_reply_tag &&
            pk.body.hello_reply.session_id == 0) {
          last_banner_ = pk.body.hello_reply;
          ++stats_.ready_banners;
          cv_.notify_all();
        } else if (pk.which_body == armlink_Packet_reply_tag &&
                   pk.body.reply.which_body == armlink_Reply_telemetry_tag &&
                   telemetry_.size() < 20000) {
          telemetry_.push_back({elapsed_s(), pk.body.reply.body.telemetry});
        }
      }
      // With no client on the pty the master reports a hang-up: drop what the MCU sends.
      if (!(p[1].revents & POLLHUP)) forward(buf.data(), size_t(n), false);
    }
    if (p[1].revents & POLLIN) {
      const ssize_t n = ::read(master_, buf.data(), buf.size());
      if (n > 0) forward(buf.data(), size_t(n), true);
    }
    if ((p[1].revents & POLLHUP) && !(p[0].revents & POLLIN))
      std::this_thread::sleep_for(std::chrono::milliseconds(5));  // no client: don't spin
  }
}

}  // namespace sg::test
