// A multi-index hash of binary descriptors (Norouzi, Punjani, Fleet, "Fast Search in Hamming
// Space with Multi-Index Hashing", CVPR 2012): every row is cut into 16-bit substrings and each
// substring position has its own hash table (65536 buckets). A query's candidates are the rows
// that agree with it, on at least one substring, within `probe_radius` bits; its k nearest
// neighbours are then taken among the candidates by their exact Hamming distance over the whole
// row. By the pigeonhole principle a row within m * (probe_radius + 1) - 1 bits of the query
// (m tables) is always a candidate; farther neighbours are found with a probability that falls
// with their distance, so the search is approximate beyond that.
//
// Substrings whose bits are far from balanced hash most rows into a few buckets and would make
// nearly every row a candidate: FREAK's fine pairs (bits 256-511, the small central fields) do
// (on Oxford graf img1 the last 16-bit substring puts two rows in one bucket with probability
// 0.22; the first 16 substrings, 0.0005-0.0025). A table is kept only when that probability, on
// the train rows, is at most `max_collision`; the lowest one is always kept.
//
//   sg::features::BinaryIndex index(model_descriptors);            // built once
//   index.knn(query_descriptors, 6, neighbours);                   // per image
//   auto m = sg::features::make_binary_index_matcher(model_descriptors);   // as a cv matcher
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include <cstdint>
#include <vector>

namespace sg::features {

struct BinaryIndexOptions {
  int probe_radius = 1;  // 0..2: buckets probed per substring differ from the query's in <= this
  double max_collision = 0.004;  // P(two train rows share a bucket) of a kept table, at most
};

class BinaryIndex {
 public:
  // `train`: CV_8U rows of an even number of bytes (2..128). Throws std::invalid_argument with
  // one line otherwise. The rows are copied.
  explicit BinaryIndex(const cv::Mat& train, BinaryIndexOptions options = {});

  int rows() const { return train_.rows; }
  // Substring tables kept (of the row's bytes / 2) and the pigeonhole radius: every row within
  // this many bits of a query is one of its candidates.
  int tables() const { return static_cast<int>(table_substring_.size()); }
  int guaranteed_radius() const { return tables() * (options_.probe_radius + 1) - 1; }

  // For every query row the (at most) k nearest candidate rows, nearest first (DMatch: queryIdx,
  // trainIdx, Hamming distance). A row gets fewer than k when it has fewer candidates.
  void knn(const cv::Mat& query, int k, std::vector<std::vector<cv::DMatch>>& out) const;

 private:
  void search(const std::uint8_t* q, int k, std::vector<std::uint32_t>& seen, std::uint32_t stamp,
              std::vector<int>& candidates, std::vector<cv::DMatch>& out) const;

  cv::Mat train_;
  BinaryIndexOptions options_;
  std::vector<int> table_substring_;  // the substring (byte pair) each kept table hashes
  // Per table: bucket b's rows are rows_[t][offsets_[t][b] .. offsets_[t][b + 1]); occupied_ marks
  // the non-empty buckets (8 KB a table, so most probes never touch the offsets).
  std::vector<std::vector<std::uint32_t>> offsets_, rows_;
  std::vector<std::vector<std::uint64_t>> occupied_;
};

// BinaryIndex behind cv::DescriptorMatcher (knnMatch only; no masks, one train set), for code
// that takes a matcher. Throws as BinaryIndex.
cv::Ptr<cv::DescriptorMatcher> make_binary_index_matcher(const cv::Mat& train,
                                                         BinaryIndexOptions options = {});

}  // namespace sg::features
