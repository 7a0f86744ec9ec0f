#include "serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace armfw::emu {
namespace {
bool make_raw(int fd) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) return false;
  cfmakeraw(&t);
  cfsetispeed(&t, B115200);
  cfsetospeed(&t, B115200);
  return tcsetattr(fd, TCSANOW, &t) == 0;
}
}  // namespace

SerialEnd SerialEnd::open_pty() {
  SerialEnd s;
  const int m = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (m < 0 || grantpt(m) != 0 || unlockpt(m) != 0) {
    s.error_ = std::string("cannot create a pseudo-terminal: ") + std::strerror(errno);
    if (m >= 0) close(m);
    return s;
  }
  const char* name = ptsname(m);
  s.path_ = name ? name : "";
  // Hold the slave open and raw: without it the line discipline would echo and translate
  // bytes before the host opens the port, and reads would fail with EIO.
  s.keep_open_fd_ = open(s.path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (s.keep_open_fd_ < 0 || !make_raw(s.keep_open_fd_)) {
    s.error_ = "cannot configure " + s.path_ + ": " + std::strerror(errno);
    close(m);
    return s;
  }
  s.fd_ = m;
  return s;
}

SerialEnd SerialEnd::open_device(const std::string& path) {
  SerialEnd s;
  s.path_ = path;
  const int fd = open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) {
    s.error_ = "cannot open " + path + ": " + std::strerror(errno);
    return s;
  }
  if (isatty(fd) && !make_raw(fd)) {
    s.error_ = "cannot set raw mode on " + path + ": " + std::strerror(errno);
    close(fd);
    return s;
  }
  s.fd_ = fd;
  return s;
}

SerialEnd::SerialEnd(SerialEnd&& o) noexcept
    : fd_(o.fd_),
      keep_open_fd_(o.keep_open_fd_),
      path_(std::move(o.path_)),
      error_(std::move(o.error_)) {
  o.fd_ = o.keep_open_fd_ = -1;
}

SerialEnd::~SerialEnd() {
  if (fd_ >= 0) close(fd_);
  if (keep_open_fd_ >= 0) close(keep_open_fd_);
}

size_t SerialEnd::read_some(uint8_t* buf, size_t cap) {
  const ssize_t n = ::read(fd_, buf, cap);
  return n > 0 ? size_t(n) : 0;
}

size_t SerialEnd::write_all(const uint8_t* data, size_t n) {
  // Like a UART: bytes leave whether or not anyone listens. If the pty buffer is full (no
  // host reading), wait at most ~1 ms and drop the rest rather than slow the control loop.
  size_t done = 0;
  for (int spins = 0; done < n && spins < 2; ++spins) {
    const ssize_t w = ::write(fd_, data + done, n - done);
    if (w > 0) {
      done += size_t(w);
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EINTR) break;
    pollfd p{fd_, POLLOUT, 0};
    if (spins == 0) poll(&p, 1, 1);
  }
  return done;
}

void SerialEnd::wait_readable(int timeout_us) {
  if (timeout_us <= 0) return;
  timespec ts{0, long(timeout_us) * 1000L};
  pollfd p{fd_, POLLIN, 0};
  ppoll(&p, 1, &ts, nullptr);
}

}  // namespace armfw::emu
