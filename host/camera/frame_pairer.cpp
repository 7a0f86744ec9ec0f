#include "camera/frame_pairer.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace sg::camera {

FramePairer::FramePairer(int64_t max_skew_ns, int64_t warn_skew_ns, std::size_t max_queue)
    : max_skew_ns_(max_skew_ns),
      warn_skew_ns_(std::min(warn_skew_ns, max_skew_ns)),
      max_queue_(max_queue) {
  if (max_skew_ns <= 0 || warn_skew_ns <= 0 || max_queue == 0)
    throw std::invalid_argument("FramePairer: skews and queue length must be > 0");
}

void FramePairer::push(std::deque<TimedFrame>& q, uint64_t& dropped, TimedFrame frame) {
  // A timestamp going backwards means the sensor restarted: what is queued is stale.
  if (!q.empty() && frame.t_ns <= q.back().t_ns) {
    dropped += q.size();
    q.clear();
  }
  q.push_back(std::move(frame));
  while (q.size() > max_queue_) {
    q.pop_front();
    ++dropped;
  }
}

void FramePairer::push_left(TimedFrame frame) {
  push(left_, stats_.dropped_left, std::move(frame));
}
void FramePairer::push_right(TimedFrame frame) {
  push(right_, stats_.dropped_right, std::move(frame));
}

std::optional<PairedFrames> FramePairer::pop() {
  while (!left_.empty() && !right_.empty()) {
    TimedFrame& l = left_.front();
    TimedFrame& r = right_.front();
    const int64_t d = l.t_ns - r.t_ns;
    if (std::llabs(d) <= max_skew_ns_) {
      // The fronts are close enough; still prefer a later frame on the other side if it is closer
      // (the front may be a frame whose partner was dropped).
      if (d > 0 && right_.size() > 1 && std::llabs(l.t_ns - right_[1].t_ns) < std::llabs(d)) {
        right_.pop_front();
        ++stats_.dropped_right;
        continue;
      }
      if (d < 0 && left_.size() > 1 && std::llabs(left_[1].t_ns - r.t_ns) < std::llabs(d)) {
        left_.pop_front();
        ++stats_.dropped_left;
        continue;
      }
      PairedFrames p{std::move(l), std::move(r)};
      left_.pop_front();
      right_.pop_front();
      ++stats_.paired;
      const int64_t a = std::llabs(p.skew_ns());
      stats_.max_abs_skew_ns = std::max(stats_.max_abs_skew_ns, a);
      if (a > warn_skew_ns_) ++stats_.skew_warnings;
      return p;
    }
    // Too far apart: the older one can never pair (later frames on the other side are later still).
    if (d < 0) {
      left_.pop_front();
      ++stats_.dropped_left;
    } else {
      right_.pop_front();
      ++stats_.dropped_right;
    }
  }
  return std::nullopt;
}

}  // namespace sg::camera
