#include "features/matching.hpp"

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>

#include <cfloat>
#include <climits>
#include <stdexcept>

namespace sg::features {
namespace {

constexpr int kNoDistance = 1 << 30;  // larger than any Hamming distance, exact in float

#if CV_SIMD128
inline unsigned popcount_xor16(const std::uint8_t* a, const std::uint8_t* b) {
  return cv::v_reduce_sum(cv::v_popcount(cv::v_load(a) ^ cv::v_load(b)));
}
#endif

// Distance of 16-byte blocks [from, to) of two rows.
inline int hamming_blocks(const std::uint8_t* a, const std::uint8_t* b, int from, int to) {
  int d = 0;
#if CV_SIMD128
  for (int i = from; i < to; i += 16) d += static_cast<int>(popcount_xor16(a + i, b + i));
#else
  for (int i = from; i < to; ++i) d += __builtin_popcount(static_cast<unsigned>(a[i] ^ b[i]));
#endif
  return d;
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

int hamming_distance(const std::uint8_t* a, const std::uint8_t* b, int bytes) {
  const int blocks = bytes / 16 * 16;
  int d = hamming_blocks(a, b, 0, blocks);
  for (int i = blocks; i < bytes; ++i) d += __builtin_popcount(static_cast<unsigned>(a[i] ^ b[i]));
  return d;
}

void hamming_knn2(const cv::Mat& query, const cv::Mat& train, std::vector<Knn2>& out) {
  check_pair(query, train, CV_8U);
  const int nq = query.rows, nt = train.rows, bytes = query.cols;
  out.resize(nq);
  const bool saccadic = bytes >= 32 && bytes % 16 == 0;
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
  std::vector<Knn2> fwd, bwd;
  knn2(d1, d2, norm, options, fwd);
  if (options.cross_check) knn2(d2, d1, norm, options, bwd);
  std::vector<cv::DMatch> out;
  for (const Knn2& k : fwd) {
    if (k[0].trainIdx < 0) continue;
    if (options.ratio < 1.f && k[1].trainIdx >= 0 &&
        !(k[0].distance < options.ratio * k[1].distance))
      continue;
    if (options.cross_check && bwd[k[0].trainIdx][0].trainIdx != k[0].queryIdx) continue;
    out.push_back(k[0]);
  }
  return out;
}

}  // namespace sg::features
