// The emulator's end of the serial line: a new pseudo-terminal (default) or an existing
// device. Raw mode, non-blocking.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace armfw::emu {

class SerialEnd {
 public:
  // Creates a pseudo-terminal; path() is the device the host opens. Throws nothing: on failure
  // ok() is false and error() says why.
  static SerialEnd open_pty();
  static SerialEnd open_device(const std::string& path);

  SerialEnd(SerialEnd&& o) noexcept;
  SerialEnd& operator=(SerialEnd&&) = delete;
  ~SerialEnd();

  bool ok() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }
  const std::string& error() const { return error_; }

  // Reads what is available now (never blocks). Returns bytes read (0 = none).
  size_t read_some(uint8_t* buf, size_t cap);
  // Writes the bytes, waiting at most ~1 ms for room; returns bytes written (rest dropped).
  size_t write_all(const uint8_t* data, size_t n);
  // Waits up to timeout_us for input.
  void wait_readable(int timeout_us);

 private:
  SerialEnd() = default;
  int fd_ = -1;
  int keep_open_fd_ = -1;  // our own handle on the pty slave, so it never hangs up
  std::string path_;
  std::string error_;
};

}  // namespace armfw::emu
