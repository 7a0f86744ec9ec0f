// A UART's speed on a pseudo-terminal: a pty moves bytes instantly, a real line at B baud
// moves one 8N1 byte per 10/B seconds. The pacer holds bytes back until the wire would have
// carried them, in each direction, so latency measured against the emulator is a line's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>

namespace armfw::emu {

class LinePacer {
 public:
  explicit LinePacer(int baud) : ns_per_byte_(baud > 0 ? 10'000'000'000LL / baud : 0) {}
  bool enabled() const { return ns_per_byte_ > 0; }

  // Bytes entering the line at now_ns.
  void push(const uint8_t* data, size_t n, int64_t now_ns) {
    int64_t t = last_ > now_ns ? last_ : now_ns;
    for (size_t i = 0; i < n; ++i) {
      t += ns_per_byte_;
      q_.push_back({t, data[i]});
    }
    last_ = t;
  }
  // Bytes that have arrived by now_ns, into out (at most cap). Returns the count.
  size_t pop(int64_t now_ns, uint8_t* out, size_t cap) {
    size_t n = 0;
    while (n < cap && !q_.empty() && q_.front().t <= now_ns) {
      out[n++] = q_.front().b;
      q_.pop_front();
    }
    return n;
  }
  bool empty() const { return q_.empty(); }

 private:
  struct Byte {
    int64_t t;
    uint8_t b;
  };
  int64_t ns_per_byte_;
  int64_t last_ = 0;
  std::deque<Byte> q_;
};

}  // namespace armfw::emu
