#include "features/matching.hpp"

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>

#include <algorithm>
#include <cfloat>
#include <climits>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace sg::features {
namespace {

constexpr int kNoDistance = 1 << 30;  // larger than any Hamming distance, exact in float

// Distance of 16-byte blocks [from, to) of two rows (to - from <= 496: per-byte counts <= 248).
inline int hamming_blocks(const std::uint8_t* a, const std::uint8_t* b, int from, int to) {
#if CV_SIMD128
  cv::v_uint8x16 acc = cv::v_setzero_u8();
  for (int i = from; i < to; i += 16) acc += cv::v_popcount(cv::v_load(a + i) ^ cv::v_load(b + i));
  return static_cast<int>(cv::v_reduce_sum(acc));
#else
  int d = 0;
  for (int i = from; i < to; ++i) d += __builtin_popcount(static_cast<unsigned>(a[i] ^ b[i]));
  return d;
#endif
}

inline void insert(Knn2& k, int train, int d) {
  if (d < k[0].distance) {
    k[1] = k[0];
    k[0].trainIdx = train;
    k[0].distance = static_cast<float>(d);
  } else if (d < k[1].distance) {
    k[1].trainIdx = train;
    k[1].distance = static_cast<float>(d);
  }
}

void check_pair(const cv::Mat& q, const cv::Mat& t, int type) {
  if (q.empty() || t.empty()) return;
  if (q.type() != type || t.type() != type || q.cols != t.cols)
    throw std::invalid_argument("descriptor sets differ in type or width");
}

std::vector<Knn2> from_opencv(const std::vector<std::vector<cv::DMatch>>& m, int rows) {
  std::vector<Knn2> out(rows);
  for (int i = 0; i < rows; ++i) {
    out[i][0] = out[i][1] = cv::DMatch(i, -1, FLT_MAX);
    if (i < static_cast<int>(m.size())) {
      for (size_t k = 0; k < m[i].size() && k < 2; ++k) out[i][k] = m[i][k];
    }
  }
  return out;
}

}  // namespace

#if defined(__x86_64__) && defined(__GNUC__)
// On x86-64 the 128-bit popcount is a dozen instructions per 16 bytes (SSE2 has none); the 64-bit
// popcnt instruction, where the CPU has it (chosen once at load time), is one per 8 bytes.
__attribute__((target_clones("popcnt", "default"))) int hamming_distance(const std::uint8_t* a,
                                                                         const std::uint8_t* b,
                                                                         int bytes) {
  int d = 0, i = 0;
  for (; i + 8 <= bytes; i += 8) {
    std::uint64_t x, y;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    d += __builtin_popcountll(x ^ y);
  }
  for (; i < bytes; ++i) d += __builtin_popcount(static_cast<unsigned>(a[i] ^ b[i]));
  return d;
}
__attribute__((target_clones("popcnt", "default"))) int hamming_distance_bounded(
    const std::uint8_t* a, const std::uint8_t* b, int bytes, int bound) {
  int d = 0, i = 0;
  for (; i + 16 <= bytes; i += 16) {
    std::uint64_t x[2], y[2];
    std::memcpy(x, a + i, 16);
    std::memcpy(y, b + i, 16);
    d += __builtin_popcountll(x[0] ^ y[0]) + __builtin_popcountll(x[1] ^ y[1]);
    if (d > bound) return d;
  }
  for (; i < bytes; ++i) d += __builtin_popcount(static_cast<unsigned>(a[i] ^ b[i]));
  return d;
}
#else
int hamming_distance_bounded(const std::uint8_t* a, const std::uint8_t* b, int bytes, int bound) {
  int d = 0, i = 0;
  for (; i + 16 <= bytes; i += 16) {
    d += hamming_blocks(a, b, i, i + 16);
    if (d > bound) return d;
  }
  for (; i < bytes; ++i) d += __builtin_popcount(static_cast<unsigned>(a[i] ^ b[i]));
  return d;
}

int hamming_distance(const std::uint8_t* a, const std::uint8_t* b, int bytes) {
  int d = 0, i = 0;
  for (; i + 16 <= bytes; i += 256)
    d += hamming_blocks(a, b, i, std::min(bytes / 16 * 16, i + 256));
  for (i = bytes / 16 * 16; i < bytes; ++i)
    d += __builtin_popcount(static_cast<unsigned>(a[i] ^ b[i]));
  return d;
}
#endif

void hamming_knn2(const cv::Mat& query, const cv::Mat& train, std::vector<Knn2>& out) {
  check_pair(query, train, CV_8U);
  const int nq = query.rows, nt = train.rows, bytes = query.cols;
  out.resize(nq);
  const bool saccadic = bytes >= 32 && bytes % 16 == 0 && bytes <= 496;
  cv::parallel_for_(
      cv::Range(0, nq),
      [&](const cv::Range& r) {
        for (int i = r.start; i < r.end; ++i) {
          Knn2& k = out[i];
          k[0] = k[1] = cv::DMatch(i, -1, static_cast<float>(kNoDistance));
          const std::uint8_t* a = query.ptr<std::uint8_t>(i);
          int bound = kNoDistance;  // current second-best distance
          for (int j = 0; j < nt; ++j) {
            const std::uint8_t* b = train.ptr<std::uint8_t>(j);
            int d;
            if (saccadic) {
              d = hamming_blocks(a, b, 0, 16);
              if (d >= bound) continue;  // the full distance can only be larger
              d += hamming_blocks(a, b, 16, bytes);
            } else {
              d = hamming_distance(a, b, bytes);
            }
            if (d < bound) {
              insert(k, j, d);
              bound = static_cast<int>(k[1].distance);
            }
          }
        }
      },
      std::max(1.0, nq / 64.0));
}

void hamming_knn2_cross(const cv::Mat& query, const cv::Mat& train, std::vector<Knn2>& fwd,
                        std::vector<int>& bwd) {
  check_pair(query, train, CV_8U);
  const int nq = query.rows, nt = train.rows, bytes = query.cols;
  fwd.resize(nq);
  const bool split = bytes >= 32 && bytes % 16 == 0 && bytes <= 496;
  const int stripes = std::max(1, std::min(cv::getNumThreads(), std::max(1, nq / 64)));
  // Per stripe, the nearest query row of every train row: (distance, query index).
  std::vector<std::vector<std::pair<int, int>>> col(
      stripes, std::vector<std::pair<int, int>>(nt, {kNoDistance, -1}));
  cv::parallel_for_(
      cv::Range(0, stripes),
      [&](const cv::Range& r) {
        for (int s = r.start; s < r.end; ++s) {
          auto& cb = col[s];
          const int i0 = static_cast<int>(static_cast<long>(nq) * s / stripes);
          const int i1 = static_cast<int>(static_cast<long>(nq) * (s + 1) / stripes);
          for (int i = i0; i < i1; ++i) {
            Knn2& k = fwd[i];
            k[0] = k[1] = cv::DMatch(i, -1, static_cast<float>(kNoDistance));
            const std::uint8_t* a = query.ptr<std::uint8_t>(i);
            int bound = kNoDistance;
            for (int j = 0; j < nt; ++j) {
              const std::uint8_t* b = train.ptr<std::uint8_t>(j);
              int d;
              if (split) {
                d = hamming_blocks(a, b, 0, 16);
                if (d >= bound && d >= cb[j].first) continue;  // useful to neither side
                d += hamming_blocks(a, b, 16, bytes);
              } else {
                d = hamming_distance(a, b, bytes);
              }
              if (d < bound) {
                insert(k, j, d);
                bound = static_cast<int>(k[1].distance);
              }
              if (d < cb[j].first) cb[j] = {d, i};
            }
          }
        }
      },
      stripes);
  bwd.assign(nt, -1);
  for (int j = 0; j < nt; ++j) {
    std::pair<int, int> best = {kNoDistance, -1};
    for (int s = 0; s < stripes; ++s)
      if (col[s][j].second >= 0 && col[s][j] < best) best = col[s][j];
    bwd[j] = best.second;
  }
}

void knn2(const cv::Mat& query, const cv::Mat& train, int norm, const MatchOptions& options,
          std::vector<Knn2>& out) {
  const bool binary = norm == cv::NORM_HAMMING;
  check_pair(query, train, binary ? CV_8U : CV_32F);
  if (query.empty() || train.empty()) {
    out.assign(query.rows, Knn2{cv::DMatch(0, -1, FLT_MAX), cv::DMatch(0, -1, FLT_MAX)});
    for (int i = 0; i < query.rows; ++i) out[i][0].queryIdx = out[i][1].queryIdx = i;
    return;
  }
  const bool approximate =
      options.method == MatchMethod::flann ||
      (options.method == MatchMethod::automatic && train.rows > options.large_set_rows);
  std::vector<std::vector<cv::DMatch>> m;
  if (binary && !approximate) {
    hamming_knn2(query, train, out);
    return;
  }
  if (!approximate) {
    cv::BFMatcher(cv::NORM_L2).knnMatch(query, train, m, 2);
  } else if (binary) {
    cv::FlannBasedMatcher lsh(cv::makePtr<cv::flann::LshIndexParams>(12, 20, 2),
                              cv::makePtr<cv::flann::SearchParams>(options.flann_checks));
    lsh.knnMatch(query, train, m, 2);
  } else {
    cv::FlannBasedMatcher kd(cv::makePtr<cv::flann::KDTreeIndexParams>(4),
                             cv::makePtr<cv::flann::SearchParams>(options.flann_checks));
    kd.knnMatch(query, train, m, 2);
  }
  out = from_opencv(m, query.rows);
}

std::vector<cv::DMatch> match_descriptors(const cv::Mat& d1, const cv::Mat& d2, int norm,
                                          const MatchOptions& options) {
  std::vector<Knn2> fwd;
  std::vector<int> back;  // nearest d1 row of every d2 row (cross-check)
  const bool exact_hamming =
      norm == cv::NORM_HAMMING && !d1.empty() && !d2.empty() &&
      (options.method == MatchMethod::brute_force ||
       (options.method == MatchMethod::automatic && d2.rows <= options.large_set_rows));
  if (exact_hamming && options.cross_check) {
    hamming_knn2_cross(d1, d2, fwd, back);
  } else {
    knn2(d1, d2, norm, options, fwd);
    if (options.cross_check) {
      std::vector<Knn2> bwd;
      knn2(d2, d1, norm, options, bwd);
      back.resize(bwd.size());
      for (size_t j = 0; j < bwd.size(); ++j) back[j] = bwd[j][0].trainIdx;
    }
  }
  std::vector<cv::DMatch> out;
  for (const Knn2& k : fwd) {
    if (k[0].trainIdx < 0) continue;
    if (options.ratio < 1.f && k[1].trainIdx >= 0 &&
        !(k[0].distance < options.ratio * k[1].distance))
      continue;
    if (options.cross_check && back[k[0].trainIdx] != k[0].queryIdx) continue;
    out.push_back(k[0]);
  }
  return out;
}

}  // namespace sg::features
