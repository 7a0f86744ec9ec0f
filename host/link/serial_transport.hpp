// A serial port: raw 8N1, chosen baud rate, reads with a timeout. Real UARTs and USB adapters
// go through libserialport; pseudo-terminals (the emulator, QEMU, relays), which libserialport
// does not accept, go through POSIX termios directly.
// Errors are sg::link::LinkError with one line naming the port and the cause
// ("no such port", "permission denied", "device disappeared").
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

struct sp_port;

namespace sg::link {

class LinkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SerialTransport {
 public:
  // Opens `path` at `baud`. Throws LinkError.
  SerialTransport(const std::string& path, int baud);
  ~SerialTransport();
  SerialTransport(const SerialTransport&) = delete;
  SerialTransport& operator=(const SerialTransport&) = delete;

  // Reads up to cap bytes, waiting at most timeout_ms for the first. Returns 0 on timeout.
  // Throws LinkError when the device fails or disappears.
  size_t read(uint8_t* buf, size_t cap, unsigned timeout_ms);
  // Writes everything (blocking up to timeout_ms). Throws LinkError.
  void write(const uint8_t* data, size_t n, unsigned timeout_ms = 1000);

  const std::string& path() const { return path_; }

 private:
  [[noreturn]] void fail(const char* what, int code) const;
  void open_termios(int baud);
  sp_port* port_ = nullptr;
  int fd_ = -1;  // termios path
  std::string path_;
};

}  // namespace sg::link
