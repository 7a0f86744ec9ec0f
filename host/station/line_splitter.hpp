// Bytes from the line into lines. A line ends at LF; a CR before it is dropped. A line longer
// than max_len is garbage: it is cut and reported as overlong, and the splitter resynchronises
// at the next LF. Reply lines of the calls here are < 200 characters.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sg::station {

struct Line {
  std::string text;
  bool overlong = false;  // more than max_len bytes before the LF (text holds the first max_len)
  bool had_cr = false;    // ended in CR LF (a request or reply) rather than a bare LF
};

class LineSplitter {
 public:
  explicit LineSplitter(size_t max_len = 512) : max_len_(max_len) {}

  // Appends bytes; returns the lines they completed (in order).
  std::vector<Line> push(const uint8_t* data, size_t n);
  // The bytes of an unfinished line (for logging), and forgetting them.
  const std::string& partial() const { return buf_; }
  void clear() {
    buf_.clear();
    overlong_ = false;
  }

 private:
  size_t max_len_;
  std::string buf_;
  bool overlong_ = false;
};

}  // namespace sg::station
