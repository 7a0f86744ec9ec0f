// Session rules of the armlink protocol, both ends, portable (no heap, no clock of its own:
// callers pass the time in milliseconds).
//
// Host -> MCU commands carry seq = 1, 2, 3, ... (0 is reserved for Hello and Heartbeat).
// The MCU executes a command only when seq == last_executed + 1; it answers every command
// with Ack/Nack{seq}. A command with seq <= last_executed that is still in the MCU's reply
// cache is a duplicate (a retransmission whose first answer was lost): the cached answer is
// sent again and nothing is executed. Anything else (a gap) is ignored; the host's
// retransmission fills it. A Hello with a new session_id resets the sequence.
// A command whose reply comes later (a MoveToPose is answered once its check is over) is
// defer()red: it counts as executed, and until complete() gives its reply a retransmission of
// it is kPending (send nothing: the reply follows).
#pragma once
#include <cstddef>
#include <cstdint>

#include "armlink.pb.h"

namespace armlink {

// ---- MCU side ----------------------------------------------------------------------------

class McuSession {
 public:
  static constexpr int kReplyCache = 8;  // >= the host window

  enum class Verdict : uint8_t {
    kExecute,    // new, in order: execute, then record() the reply
    kDuplicate,  // already executed: resend cached() reply, execute nothing
    kIgnore,     // out of order or stale beyond the cache: drop silently
    kPending,    // executed, its reply not ready yet (defer()): send nothing, execute nothing
  };

  // A Hello. Returns true when it starts a new session (sequence reset), false for a duplicate
  // Hello of the current session (answer it again, change nothing).
  bool on_hello(uint32_t session_id);

  Verdict classify(uint32_t seq) const;
  void record(uint32_t seq, const armlink_Reply& reply);
  // seq is executed, its reply comes later: complete(seq, reply) records it (if seq is still
  // within the cache: a host keeps at most 4 commands outstanding, so it is).
  void defer(uint32_t seq);
  void complete(uint32_t seq, const armlink_Reply& reply);
  const armlink_Reply* cached(uint32_t seq) const;

  bool connected() const { return session_id_ != 0; }
  uint32_t session_id() const { return session_id_; }
  uint32_t last_executed() const { return last_; }
  void disconnect() { session_id_ = 0; }

 private:
  struct Entry {
    uint32_t seq = 0;
    bool pending = false;  // defer()red, no reply yet
    armlink_Reply reply = armlink_Reply_init_zero;
  };
  uint32_t session_id_ = 0;
  uint32_t last_ = 0;
  Entry cache_[kReplyCache];
};

// ---- host side ---------------------------------------------------------------------------

// Bounded retransmission window. The host keeps a copy of each outstanding frame and resends
// it when `timeout_ms` passes without an answer, at most `max_tries` times.
class HostWindow {
 public:
  static constexpr int kWindow = 4;
  static constexpr size_t kFrameCap = 720;

  struct Slot {
    bool used = false;
    uint32_t seq = 0;
    uint32_t sent_ms = 0;
    uint8_t tries = 0;
    size_t len = 0;
    uint8_t frame[kFrameCap];
  };

  HostWindow(uint32_t timeout_ms = 100, uint8_t max_tries = 10)
      : timeout_ms_(timeout_ms), max_tries_(max_tries) {}

  bool full() const;
  // Next sequence number to use (not consumed until add()).
  uint32_t next_seq() const { return next_; }
  // Stores a frame to (re)send. False when the window is full or the frame too large.
  bool add(uint32_t seq, const uint8_t* frame, size_t len, uint32_t now_ms);
  // An answer for `seq` arrived: frees the slot. False if it was not outstanding.
  bool complete(uint32_t seq);
  // Slot due for retransmission at now_ms (its counters updated), or nullptr.
  // A slot that used up its tries is returned once with tries > max_tries: the caller gives up.
  Slot* due(uint32_t now_ms);
  void release(Slot* s) { s->used = false; }
  void reset(uint32_t first_seq = 1);
  uint8_t max_tries() const { return max_tries_; }
  uint32_t timeout_ms() const { return timeout_ms_; }
  int outstanding() const;

 private:
  Slot slots_[kWindow];
  uint32_t next_ = 1;
  uint32_t timeout_ms_;
  uint8_t max_tries_;
};

}  // namespace armlink
