// The emulator's UART receiver: a fixed receive ring between the line and the firmware, as on
// the board (USART1 interrupt -> ring -> main loop). Bytes that find the ring full are lost and
// counted, which is what the board's driver reports as an overrun; the core turns the count
// into FAULT_RX_OVERFLOW. The default ring (the board's 1024 bytes), drained after every read
// from the pty, never overflows; a smaller one (armfw-emu --rx-ring) injects overruns.
//
//   UartRx rx(1024);   rx.receive(buf, n);   n = rx.drain(out, cap);   rx.overruns()
#pragma once

#include <cstddef>
#include <cstdint>

namespace armfw::emu {

class UartRx {
 public:
  static constexpr size_t kMaxRing = 4096;

  // A ring of `size` bytes (clamped to 1..kMaxRing).
  explicit UartRx(size_t size = 1024) : size_(size < 1 ? 1 : (size > kMaxRing ? kMaxRing : size)) {}

  // Bytes off the line: what fits goes into the ring, the rest is lost.
  void receive(const uint8_t* data, size_t n) {
    for (size_t i = 0; i < n; ++i) {
      if (count_ == size_) {
        ++overruns_;
        continue;
      }
      ring_[(head_ + count_) % size_] = data[i];
      ++count_;
    }
  }

  // Takes up to cap bytes out of the ring (what the main loop reads); returns the count.
  size_t drain(uint8_t* out, size_t cap) {
    size_t k = 0;
    for (; k < cap && count_ > 0; ++k, --count_) {
      out[k] = ring_[head_];
      head_ = (head_ + 1) % size_;
    }
    return k;
  }

  uint32_t overruns() const { return overruns_; }
  size_t size() const { return size_; }

 private:
  size_t size_;
  uint8_t ring_[kMaxRing] = {};
  size_t head_ = 0, count_ = 0;
  uint32_t overruns_ = 0;
};

}  // namespace armfw::emu
