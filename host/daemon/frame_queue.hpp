// A bounded queue between two threads that never makes the producer wait: when it is full, the
// oldest item is dropped (a vision cell wants the newest frame, not a backlog).
//
//   sg::daemon::DropOldestQueue<Frame> q(2);
//   q.push(frame);                                   // producer; counts what it drops
//   std::optional<Frame> f = q.pop(100ms);           // consumer; nullopt on timeout or close()
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>

namespace sg::daemon {

template <class T>
class DropOldestQueue {
 public:
  explicit DropOldestQueue(size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}

  // Returns true if an older item was dropped to make room.
  bool push(T item) {
    bool dropped = false;
    {
      std::lock_guard<std::mutex> lk(mu_);
      if (q_.size() >= capacity_) {
        q_.pop_front();
        ++dropped_;
        dropped = true;
      }
      q_.push_back(std::move(item));
      ++pushed_;
    }
    cv_.notify_one();
    return dropped;
  }

  // Waits at most `timeout` for an item; nullopt on timeout or once closed and empty.
  std::optional<T> pop(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lk(mu_);
    cv_.wait_for(lk, timeout, [&] { return !q_.empty() || closed_; });
    if (q_.empty()) return std::nullopt;
    T item = std::move(q_.front());
    q_.pop_front();
    return item;
  }

  // Wakes every waiting consumer; later pushes are still accepted.
  void close() {
    {
      std::lock_guard<std::mutex> lk(mu_);
      closed_ = true;
    }
    cv_.notify_all();
  }

  uint64_t dropped() const {
    std::lock_guard<std::mutex> lk(mu_);
    return dropped_;
  }
  uint64_t pushed() const {
    std::lock_guard<std::mutex> lk(mu_);
    return pushed_;
  }
  size_t size() const {
    std::lock_guard<std::mutex> lk(mu_);
    return q_.size();
  }

 private:
  size_t capacity_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<T> q_;
  bool closed_ = false;
  uint64_t dropped_ = 0, pushed_ = 0;
};

}  // namespace sg::daemon
