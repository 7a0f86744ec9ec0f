#include "link/serial_transport.hpp"

#include <fcntl.h>
#include <libserialport.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace sg::link {

[[noreturn]] void SerialTransport::fail(const char* what, int code) const {
  std::string why;
  if (code == SP_ERR_FAIL) {
    char* msg = sp_last_error_message();
    why = msg ? msg : "failed";
    sp_free_error_message(msg);
  } else if (code == SP_ERR_ARG) {
    why = "invalid argument";
  } else if (code == SP_ERR_MEM) {
    why = "out of memory";
  } else {
    why = "not supported";
  }
  throw LinkError("serial port " + path_ + ": " + what + ": " + why);
}

SerialTransport::SerialTransport(const std::string& path, int baud) : path_(path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw LinkError("serial port " + path +
                    ": no such device (is the controller plugged in / the emulator running?)");
  if (::access(path.c_str(), R_OK | W_OK) != 0)
    throw LinkError("serial port " + path +
                    ": permission denied (add yourself to the 'dialout' group)");
  // Unix98 pseudo-terminal slaves have majors 136..143.
  const bool pty = S_ISCHR(st.st_mode) && major(st.st_rdev) >= 136 && major(st.st_rdev) <= 143;
  if (pty) {
    open_termios(baud);
    return;
  }
  if (sp_get_port_by_name(path.c_str(), &port_) != SP_OK)
    throw LinkError("serial port " + path + ": not a serial device");
  if (int r = sp_open(port_, SP_MODE_READ_WRITE); r != SP_OK) {
    const std::string msg = "cannot open";
    sp_free_port(port_);
    port_ = nullptr;
    throw LinkError("serial port " + path + ": " + msg + ": " + std::strerror(errno) + " (" +
                    std::to_string(r) + ")");
  }
  sp_port_config* cfg = nullptr;
  sp_new_config(&cfg);
  sp_set_config_baudrate(cfg, baud);
  sp_set_config_bits(cfg, 8);
  sp_set_config_parity(cfg, SP_PARITY_NONE);
  sp_set_config_stopbits(cfg, 1);
  sp_set_config_flowcontrol(cfg, SP_FLOWCONTROL_NONE);
  const int r = sp_set_config(port_, cfg);
  sp_free_config(cfg);
  // A pseudo-terminal refuses some settings (flow control lines); the byte stream still works.
  if (r != SP_OK && r != SP_ERR_SUPP && r != SP_ERR_FAIL) fail("cannot configure", r);
}

void SerialTransport::open_termios(int baud) {
  fd_ = ::open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd_ < 0) throw LinkError("serial port " + path_ + ": cannot open: " + std::strerror(errno));
  termios t{};
  if (tcgetattr(fd_, &t) != 0) {
    ::close(fd_);
    throw LinkError("serial port " + path_ + ": not a terminal: " + std::strerror(errno));
  }
  cfmakeraw(&t);
  const speed_t sp = baud >= 1000000  ? B1000000
                     : baud >= 460800 ? B460800
                     : baud >= 230400 ? B230400
                     : baud >= 115200 ? B115200
                     : baud >= 57600  ? B57600
                                      : B9600;
  cfsetispeed(&t, sp);
  cfsetospeed(&t, sp);
  tcsetattr(fd_, TCSANOW, &t);
}

SerialTransport::~SerialTransport() {
  if (fd_ >= 0) ::close(fd_);
  if (port_) {
    sp_close(port_);
    sp_free_port(port_);
  }
}

size_t SerialTransport::read(uint8_t* buf, size_t cap, unsigned timeout_ms) {
  if (fd_ >= 0) {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, int(timeout_ms));
    if (r < 0 && errno != EINTR)
      throw LinkError("serial port " + path_ + ": " + std::strerror(errno));
    if (r <= 0) return 0;
    if (p.revents & (POLLHUP | POLLERR | POLLNVAL))
      throw LinkError("serial port " + path_ + ": device disappeared (the other end hung up)");
    const ssize_t n = ::read(fd_, buf, cap);
    if (n < 0 && errno != EAGAIN && errno != EINTR)
      throw LinkError("serial port " + path_ + ": device disappeared: " + std::strerror(errno));
    return n > 0 ? size_t(n) : 0;
  }
  const int n = sp_blocking_read_next(port_, buf, cap, timeout_ms);
  if (n < 0) fail("read failed (device disappeared?)", n);
  if (n == 0) {
    // A vanished USB adapter or a closed pty reads as EOF forever: check the device is there.
    struct stat st {};
    if (::stat(path_.c_str(), &st) != 0)
      throw LinkError("serial port " + path_ + ": device disappeared");
  }
  return size_t(n);
}

void SerialTransport::write(const uint8_t* data, size_t n, unsigned timeout_ms) {
  if (fd_ >= 0) {
    size_t done = 0;
    while (done < n) {
      const ssize_t w = ::write(fd_, data + done, n - done);
      if (w > 0) {
        done += size_t(w);
        continue;
      }
      if (w < 0 && errno != EAGAIN && errno != EINTR)
        throw LinkError("serial port " + path_ + ": write failed: " + std::strerror(errno));
      pollfd p{fd_, POLLOUT, 0};
      if (::poll(&p, 1, int(timeout_ms)) <= 0)
        throw LinkError("serial port " + path_ + ": write timed out");
    }
    return;
  }
  const int w = sp_blocking_write(port_, data, n, timeout_ms);
  if (w < 0) fail("write failed (device disappeared?)", w);
  if (size_t(w) != n) throw LinkError("serial port " + path_ + ": write timed out");
}

}  // namespace sg::link
