#include "codec/session.hpp"

namespace armlink {

bool McuSession::on_hello(uint32_t session_id) {
  if (session_id != 0 && session_id == session_id_) return false;
  session_id_ = session_id;
  last_ = 0;
  for (Entry& e : cache_) e.seq = 0;
  return true;
}

McuSession::Verdict McuSession::classify(uint32_t seq) const {
  if (seq == 0 || !connected()) return Verdict::kIgnore;
  if (seq == last_ + 1) return Verdict::kExecute;
  if (seq <= last_) {
    const Entry& e = cache_[seq % kReplyCache];
    if (e.seq == seq && e.pending) return Verdict::kPending;
    if (cached(seq) != nullptr) return Verdict::kDuplicate;
  }
  return Verdict::kIgnore;
}

void McuSession::record(uint32_t seq, const armlink_Reply& reply) {
  Entry& e = cache_[seq % kReplyCache];
  e.seq = seq;
  e.pending = false;
  e.reply = reply;
  last_ = seq;
}

void McuSession::defer(uint32_t seq) {
  Entry& e = cache_[seq % kReplyCache];
  e.seq = seq;
  e.pending = true;
  last_ = seq;
}

void McuSession::complete(uint32_t seq, const armlink_Reply& reply) {
  Entry& e = cache_[seq % kReplyCache];
  if (e.seq != seq || !e.pending) return;  // overwritten meanwhile, or not deferred
  e.pending = false;
  e.reply = reply;
}

const armlink_Reply* McuSession::cached(uint32_t seq) const {
  const Entry& e = cache_[seq % kReplyCache];
  return (e.seq == seq && seq != 0 && !e.pending) ? &e.reply : nullptr;
}

bool HostWindow::full() const {
  return outstanding() >= kWindow;
}

int HostWindow::outstanding() const {
  int n = 0;
  for (const Slot& s : slots_) n += s.used ? 1 : 0;
  return n;
}

bool HostWindow::add(uint32_t seq, const uint8_t* frame, size_t len, uint32_t now_ms) {
  if (len > kFrameCap) return false;
  for (Slot& s : slots_) {
    if (s.used) continue;
    s.used = true;
    s.seq = seq;
    s.sent_ms = now_ms;
    s.tries = 1;
    s.len = len;
    for (size_t i = 0; i < len; ++i) s.frame[i] = frame[i];
    if (seq >= next_) next_ = seq + 1;
    return true;
  }
  return false;
}

bool HostWindow::complete(uint32_t seq) {
  for (Slot& s : slots_) {
    if (s.used && s.seq == seq) {
      s.used = false;
      return true;
    }
  }
  return false;
}

HostWindow::Slot* HostWindow::due(uint32_t now_ms) {
  // Oldest sequence first, so the MCU can execute in order.
  Slot* best = nullptr;
  for (Slot& s : slots_) {
    if (!s.used || uint32_t(now_ms - s.sent_ms) < timeout_ms_) continue;
    if (!best || s.seq < best->seq) best = &s;
  }
  if (best) {
    best->sent_ms = now_ms;
    ++best->tries;
  }
  return best;
}

void HostWindow::reset(uint32_t first_seq) {
  for (Slot& s : slots_) s.used = false;
  next_ = first_seq;
}

}  // namespace armlink
