#include "features/binary_index.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "features/matching.hpp"

namespace sg::features {
namespace {

constexpr int kBuckets = 1 << 16;

inline std::uint32_t substring(const std::uint8_t* row, int t) {
  return static_cast<std::uint32_t>(row[2 * t]) | (static_cast<std::uint32_t>(row[2 * t + 1]) << 8);
}

// Every key within `radius` (0..2) bits of `key`, the key itself first.
void probe_keys(std::uint32_t key, int radius, std::vector<std::uint32_t>& out) {
  out.clear();
  out.push_back(key);
  if (radius < 1) return;
  for (int a = 0; a < 16; ++a) out.push_back(key ^ (1u << a));
  if (radius < 2) return;
  for (int a = 0; a < 16; ++a)
    for (int b = a + 1; b < 16; ++b) out.push_back(key ^ (1u << a) ^ (1u << b));
}

class BinaryIndexMatcher : public cv::DescriptorMatcher {
 public:
  BinaryIndexMatcher(const cv::Mat& train, BinaryIndexOptions options) : index_(train, options) {
    add(std::vector<cv::Mat>{train});
  }
  bool isMaskSupported() const override { return false; }
  cv::Ptr<cv::DescriptorMatcher> clone(bool empty_train_data) const override {
    if (empty_train_data)
      throw std::logic_error("binary index matcher: a clone without train data is not supported");
    return cv::makePtr<BinaryIndexMatcher>(*this);
  }

 protected:
  void knnMatchImpl(cv::InputArray query, std::vector<std::vector<cv::DMatch>>& matches, int k,
                    cv::InputArrayOfArrays, bool) override {
    index_.knn(query.getMat(), k, matches);
  }
  void radiusMatchImpl(cv::InputArray, std::vector<std::vector<cv::DMatch>>&, float,
                       cv::InputArrayOfArrays, bool) override {
    throw std::logic_error("binary index matcher: radiusMatch is not supported");
  }

 private:
  BinaryIndex index_;
};

}  // namespace

BinaryIndex::BinaryIndex(const cv::Mat& train, BinaryIndexOptions options) : options_(options) {
  if (train.empty() || train.type() != CV_8UC1)
    throw std::invalid_argument("binary index: needs a non-empty CV_8U descriptor matrix");
  if (train.cols % 2 != 0 || train.cols > 128)
    throw std::invalid_argument("binary index: rows of an even number of bytes up to 128, got " +
                                std::to_string(train.cols));
  if (!(options.max_collision > 0))
    throw std::invalid_argument("binary index: max_collision must be > 0");
  if (options.probe_radius < 0 || options.probe_radius > 2)
    throw std::invalid_argument("binary index: probe radius must be 0, 1 or 2, got " +
                                std::to_string(options.probe_radius));
  train_ = train.clone();
  const int substrings = train.cols / 2;
  const double n = static_cast<double>(train_.rows);
  double lowest = 2;
  int lowest_at = 0;
  std::vector<std::uint32_t> count(kBuckets + 1);
  for (int s = 0; s < substrings; ++s) {
    std::fill(count.begin(), count.end(), 0);
    for (int i = 0; i < train_.rows; ++i) ++count[substring(train_.ptr<std::uint8_t>(i), s) + 1];
    double collision = 0;
    // The probability that two distinct train rows share a bucket.
    for (int b = 1; b <= kBuckets; ++b)
      collision += static_cast<double>(count[b]) * (static_cast<double>(count[b]) - 1);
    collision /= std::max(1.0, n * (n - 1));
    if (collision < lowest) {
      lowest = collision;
      lowest_at = s;
    }
    if (collision > options.max_collision) continue;
    table_substring_.push_back(s);
    for (int b = 0; b < kBuckets; ++b) count[b + 1] += count[b];
    offsets_.push_back(count);
  }
  if (table_substring_.empty()) {
    table_substring_.push_back(lowest_at);
    std::fill(count.begin(), count.end(), 0);
    for (int i = 0; i < train_.rows; ++i)
      ++count[substring(train_.ptr<std::uint8_t>(i), lowest_at) + 1];
    for (int b = 0; b < kBuckets; ++b) count[b + 1] += count[b];
    offsets_.push_back(count);
  }
  const int tables = static_cast<int>(table_substring_.size());
  rows_.assign(tables, std::vector<std::uint32_t>(static_cast<size_t>(train.rows)));
  occupied_.assign(tables, std::vector<std::uint64_t>(kBuckets / 64, 0));
  for (int t = 0; t < tables; ++t) {
    std::vector<std::uint32_t> fill(offsets_[t].begin(), offsets_[t].end() - 1);
    for (int i = 0; i < train_.rows; ++i) {
      const std::uint32_t key = substring(train_.ptr<std::uint8_t>(i), table_substring_[t]);
      rows_[t][fill[key]++] = static_cast<std::uint32_t>(i);
      occupied_[t][key >> 6] |= std::uint64_t{1} << (key & 63);
    }
  }
}

void BinaryIndex::search(const std::uint8_t* q, int k, std::vector<std::uint32_t>& seen,
                         std::uint32_t stamp, std::vector<int>& candidates,
                         std::vector<cv::DMatch>& out) const {
  candidates.clear();
  std::vector<std::uint32_t> keys;
  keys.reserve(137);
  for (size_t t = 0; t < table_substring_.size(); ++t) {
    probe_keys(substring(q, table_substring_[t]), options_.probe_radius, keys);
    const std::vector<std::uint64_t>& occ = occupied_[t];
    const std::vector<std::uint32_t>& off = offsets_[t];
    const std::vector<std::uint32_t>& rows = rows_[t];
    for (const std::uint32_t key : keys) {
      if (!((occ[key >> 6] >> (key & 63)) & 1)) continue;
      for (std::uint32_t j = off[key]; j < off[key + 1]; ++j) {
        const std::uint32_t r = rows[j];
        if (seen[r] == stamp) continue;
        seen[r] = stamp;
        candidates.push_back(static_cast<int>(r));
      }
    }
  }
  // The k closest candidates (by distance, then row), kept sorted while the candidates are read:
  // a candidate farther than the current k-th is dropped after part of its bytes.
  auto closer = [](const cv::DMatch& a, const cv::DMatch& b) {
    return a.distance < b.distance || (a.distance == b.distance && a.trainIdx < b.trainIdx);
  };
  out.clear();
  out.reserve(static_cast<size_t>(k) + 1);
  int bound = std::numeric_limits<int>::max() - 1;  // the k-th distance once there are k
  for (const int r : candidates) {
    const int d = hamming_distance_bounded(q, train_.ptr<std::uint8_t>(r), train_.cols, bound);
    if (d > bound) continue;
    const cv::DMatch m(0, r, static_cast<float>(d));
    if (static_cast<int>(out.size()) == k && !closer(m, out.back())) continue;
    out.insert(std::upper_bound(out.begin(), out.end(), m, closer), m);
    if (static_cast<int>(out.size()) > k) out.pop_back();
    if (static_cast<int>(out.size()) == k) bound = static_cast<int>(out.back().distance);
  }
}

void BinaryIndex::knn(const cv::Mat& query, int k,
                      std::vector<std::vector<cv::DMatch>>& out) const {
  if (k < 1) throw std::invalid_argument("binary index: k must be >= 1");
  out.assign(static_cast<size_t>(query.rows), {});
  if (query.empty()) return;
  if (query.type() != CV_8UC1 || query.cols != train_.cols)
    throw std::invalid_argument("binary index: query rows of " + std::to_string(query.cols) +
                                " bytes (CV_8U) needed, index rows have " +
                                std::to_string(train_.cols));
  cv::parallel_for_(cv::Range(0, query.rows), [&](const cv::Range& range) {
    std::vector<std::uint32_t> seen(static_cast<size_t>(train_.rows), 0);
    std::vector<int> candidates;
    std::uint32_t stamp = 0;
    for (int i = range.start; i < range.end; ++i) {
      std::vector<cv::DMatch>& m = out[static_cast<size_t>(i)];
      search(query.ptr<std::uint8_t>(i), k, seen, ++stamp, candidates, m);
      for (cv::DMatch& d : m) d.queryIdx = i;
    }
  });
}

cv::Ptr<cv::DescriptorMatcher> make_binary_index_matcher(const cv::Mat& train,
                                                         BinaryIndexOptions options) {
  return cv::makePtr<BinaryIndexMatcher>(train, options);
}

}  // namespace sg::features
