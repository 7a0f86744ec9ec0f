// Pairs frames from two free-running sensors by their sensor timestamps.
//
// Each side's frames arrive in timestamp order (possibly with drops). The pairer matches each
// left frame with the right frame nearest in time; a pair whose timestamps differ by more than
// `max_skew_ns` is not formed, and the older frame is dropped. Pure logic, no threads: the
// capture code feeds it from its completion callbacks (under its own lock).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <deque>
#include <optional>

namespace sg::camera {

struct TimedFrame {
  cv::Mat image;
  int64_t t_ns = 0;
};

struct PairedFrames {
  TimedFrame left;
  TimedFrame right;
  int64_t skew_ns() const { return left.t_ns - right.t_ns; }
};

struct PairerStats {
  uint64_t paired = 0;
  uint64_t dropped_left = 0;  // left frames that never found a partner
  uint64_t dropped_right = 0;
  uint64_t skew_warnings = 0;   // pairs formed with |skew| > warn_skew_ns
  int64_t max_abs_skew_ns = 0;  // over the formed pairs
};

class FramePairer {
 public:
  // max_skew_ns: frames further apart never pair. warn_skew_ns (<= max): pairs beyond it count
  // as warnings. max_queue: frames kept per side while waiting for a partner.
  FramePairer(int64_t max_skew_ns, int64_t warn_skew_ns, std::size_t max_queue = 4);

  void push_left(TimedFrame frame);
  void push_right(TimedFrame frame);
  // The oldest pair that can be formed now, if any.
  std::optional<PairedFrames> pop();

  const PairerStats& stats() const { return stats_; }
  std::size_t pending_left() const { return left_.size(); }
  std::size_t pending_right() const { return right_.size(); }

 private:
  void push(std::deque<TimedFrame>& q, uint64_t& dropped, TimedFrame frame);

  int64_t max_skew_ns_;
  int64_t warn_skew_ns_;
  std::size_t max_queue_;
  std::deque<TimedFrame> left_;
  std::deque<TimedFrame> right_;
  PairerStats stats_;
};

}  // namespace sg::camera
