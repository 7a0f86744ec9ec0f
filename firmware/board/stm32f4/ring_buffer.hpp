// Single-producer / single-consumer byte ring, size fixed at compile time (a power of two).
// One side may be an interrupt handler: head is written only by the producer, tail only by the
// consumer, both are read with volatile semantics, so no lock is needed on a single core.
//
//   RingBuffer<512> rx;   rx.push(b) in the ISR;   while (rx.pop(b)) ... in the main loop
#pragma once

#include <cstddef>
#include <cstdint>

namespace armfw::board {

template <size_t N>
class RingBuffer {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "ring size must be a power of two");

 public:
  static constexpr size_t capacity() { return N - 1; }

  bool push(uint8_t b) {
    const size_t h = head_, next = (h + 1) & (N - 1);
    if (next == tail_) return false;
    buf_[h] = b;
    asm volatile("" ::: "memory");  // the byte is stored before the producer index moves
    head_ = next;
    return true;
  }

  bool pop(uint8_t& b) {
    const size_t t = tail_;
    if (t == head_) return false;
    b = buf_[t];
    asm volatile("" ::: "memory");
    tail_ = (t + 1) & (N - 1);
    return true;
  }

  // Copies up to n bytes out; returns the count.
  size_t pop(uint8_t* out, size_t n) {
    size_t k = 0;
    while (k < n && pop(out[k])) ++k;
    return k;
  }

  bool empty() const { return head_ == tail_; }
  size_t size() const { return (head_ - tail_) & (N - 1); }
  size_t free_space() const { return capacity() - size(); }

 private:
  uint8_t buf_[N] = {};
  volatile size_t head_ = 0;
  volatile size_t tail_ = 0;
};

}  // namespace armfw::board
