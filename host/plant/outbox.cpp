#include "plant/outbox.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <stdexcept>

namespace sg::plant {

Outbox::Outbox(size_t capacity, size_t fast_capacity)
    : capacity_(std::max<size_t>(1, capacity)),
      fast_capacity_(std::max<size_t>(1, fast_capacity)),
      wake_fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
  if (wake_fd_ < 0) throw std::runtime_error("plant bridge: eventfd failed");
}

Outbox::~Outbox() {
  ::close(wake_fd_);
}

void Outbox::signal() {
  if (woken_) return;
  woken_ = true;
  const uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_, &one, sizeof one);
}

void Outbox::drain_wake() {
  uint64_t v;
  std::lock_guard<std::mutex> lk(mu_);
  woken_ = false;
  [[maybe_unused]] const ssize_t n = ::read(wake_fd_, &v, sizeof v);
}

void Outbox::push_reliable(OutMessage m) {
  {
    std::lock_guard<std::mutex> lk(mu_);
    if (reliable_.size() >= capacity_) {
      reliable_.pop_front();
      ++dropped_;
    }
    reliable_.push_back({next_seq_++, false, std::move(m)});
    signal();
  }
}

void Outbox::push_fast(OutMessage m) {
  {
    std::lock_guard<std::mutex> lk(mu_);
    if (fast_.size() >= fast_capacity_) {
      fast_.pop_front();
      ++fast_dropped_;
    }
    fast_.push_back(std::move(m));
    signal();
  }
}

void Outbox::set_state(OutMessage m) {
  {
    std::lock_guard<std::mutex> lk(mu_);
    state_ = std::move(m);
    state_dirty_ = true;
    signal();
  }
}

void Outbox::wake() {
  {
    std::lock_guard<std::mutex> lk(mu_);
    signal();
  }
}

std::vector<Outbox::Pending> Outbox::take_unsent(size_t n) {
  std::vector<Pending> out;
  std::lock_guard<std::mutex> lk(mu_);
  for (Item& it : reliable_) {
    if (out.size() >= n) break;
    if (it.sent) continue;
    it.sent = true;
    out.push_back({it.seq, it.msg});
  }
  return out;
}

void Outbox::acked(uint64_t seq) {
  std::lock_guard<std::mutex> lk(mu_);
  const auto it =
      std::find_if(reliable_.begin(), reliable_.end(), [&](const Item& i) { return i.seq == seq; });
  if (it != reliable_.end()) reliable_.erase(it);
}

void Outbox::resend_all() {
  std::lock_guard<std::mutex> lk(mu_);
  for (Item& it : reliable_) it.sent = false;
}

std::vector<OutMessage> Outbox::take_fast() {
  std::lock_guard<std::mutex> lk(mu_);
  std::vector<OutMessage> out(std::make_move_iterator(fast_.begin()),
                              std::make_move_iterator(fast_.end()));
  fast_.clear();
  return out;
}

std::optional<OutMessage> Outbox::take_state() {
  std::lock_guard<std::mutex> lk(mu_);
  if (!state_dirty_ || !state_) return std::nullopt;
  state_dirty_ = false;
  return state_;
}

void Outbox::state_again() {
  std::lock_guard<std::mutex> lk(mu_);
  state_dirty_ = state_.has_value();
}

void Outbox::wait(std::chrono::milliseconds limit) {
  pollfd p{wake_fd_, POLLIN, 0};
  if (::poll(&p, 1, static_cast<int>(limit.count())) > 0) drain_wake();
}

size_t Outbox::queued() const {
  std::lock_guard<std::mutex> lk(mu_);
  return reliable_.size();
}

uint64_t Outbox::dropped() const {
  std::lock_guard<std::mutex> lk(mu_);
  return dropped_;
}

uint64_t Outbox::fast_dropped() const {
  std::lock_guard<std::mutex> lk(mu_);
  return fast_dropped_;
}

}  // namespace sg::plant
