#include "station/line_splitter.hpp"

namespace sg::station {

std::vector<Line> LineSplitter::push(const uint8_t* data, size_t n) {
  std::vector<Line> out;
  for (size_t i = 0; i < n; ++i) {
    const char c = char(data[i]);
    if (c == '\n') {
      const bool cr = !buf_.empty() && buf_.back() == '\r';
      if (cr) buf_.pop_back();
      out.push_back({buf_, overlong_, cr});
      clear();
    } else if (buf_.size() < max_len_) {
      buf_.push_back(c);
    } else {
      overlong_ = true;
    }
  }
  return out;
}

}  // namespace sg::station
