// What the plant bridge has still to publish, filled from the daemon's threads and emptied by
// the bridge's publisher thread. Pushing never waits on the network: it takes a mutex that the
// publisher holds only to move messages, never during a network call.
//
//   reliable  QoS 1 (events, command replies): kept, in order, until the broker acknowledges
//             them (PUBACK), across disconnections; at most `capacity` messages: when full, the
//             oldest is dropped and counted (dropped()).
//   fast      QoS 0 (poses): at most `fast_capacity`, the oldest dropped when full.
//   state     the latest state message only (retained); a newer one replaces it.
// A push makes wake_fd() (an eventfd) readable, once until the publisher's next wait or
// drain_wake(), so the publisher can poll it next to its socket.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace sg::plant {

struct OutMessage {
  std::string topic, payload;
};

class Outbox {
 public:
  explicit Outbox(size_t capacity = 1000, size_t fast_capacity = 64);
  ~Outbox();
  Outbox(const Outbox&) = delete;
  Outbox& operator=(const Outbox&) = delete;

  // Any thread.
  void push_reliable(OutMessage m);
  void push_fast(OutMessage m);
  void set_state(OutMessage m);
  void wake();  // the publisher's wait() returns

  // Publisher thread.
  struct Pending {
    uint64_t seq;
    OutMessage msg;
  };
  // Up to `n` reliable messages not yet sent on this connection, oldest first; marks them sent.
  std::vector<Pending> take_unsent(size_t n);
  void acked(uint64_t seq);  // the broker has it: forget it
  void resend_all();         // the connection is gone: everything unacknowledged goes again
  std::vector<OutMessage> take_fast();
  std::optional<OutMessage> take_state();      // the newest state, once per set_state/state_again
  void state_again();                          // take_state() returns the last state once more
  void wait(std::chrono::milliseconds limit);  // until a push or wake(), or `limit`
  int wake_fd() const { return wake_fd_; }
  void drain_wake();  // after wake_fd() was readable

  size_t capacity() const { return capacity_; }
  size_t queued() const;     // reliable messages not yet acknowledged
  uint64_t dropped() const;  // reliable messages dropped because the queue was full
  uint64_t fast_dropped() const;

 private:
  struct Item {
    uint64_t seq;
    bool sent;
    OutMessage msg;
  };
  const size_t capacity_, fast_capacity_;
  void signal();  // under mu_
  mutable std::mutex mu_;
  int wake_fd_ = -1;
  bool woken_ = false;
  std::deque<Item> reliable_;
  std::deque<OutMessage> fast_;
  std::optional<OutMessage> state_;
  bool state_dirty_ = false;
  uint64_t next_seq_ = 1, dropped_ = 0, fast_dropped_ = 0;
};

}  // namespace sg::plant
