#include "track/target_index.hpp"

#include <stdexcept>

#include "features/matching.hpp"

namespace sg::track {

TargetIndex::TargetIndex(const cv::Mat& descriptors, const IndexOptions& options)
    : train_(descriptors.clone()), options_(options) {
  if (train_.empty()) throw std::invalid_argument("target has no descriptors");
  binary_ = train_.depth() == CV_8U;
  if (!binary_ && train_.depth() != CV_32F)
    throw std::invalid_argument("target descriptors must be CV_8U (binary) or CV_32F (float)");
  if (!binary_) {
    flann_ = std::make_unique<cv::flann::Index>(
        train_, cv::flann::KDTreeIndexParams(options_.kd_trees), cvflann::FLANN_DIST_L2);
  } else if (options_.binary_lsh) {
    flann_ = std::make_unique<cv::flann::Index>(train_, cv::flann::LshIndexParams(6, 12, 1),
                                                cvflann::FLANN_DIST_HAMMING);
  }
}

TargetIndex::TargetIndex(TargetIndex&&) noexcept = default;
TargetIndex& TargetIndex::operator=(TargetIndex&&) noexcept = default;
TargetIndex::~TargetIndex() = default;

std::vector<cv::DMatch> TargetIndex::match(const cv::Mat& query) const {
  std::vector<cv::DMatch> out;
  if (query.empty()) return out;
  if (query.cols != train_.cols || query.type() != train_.type())
    throw std::invalid_argument("frame descriptors do not match the target's type or width");
  const int nq = query.rows, nt = train_.rows;
  std::vector<int> first(nq, -1), back(nt, -1);
  std::vector<float> d1(nq), d2(nq);

  if (!flann_) {  // exact popcount search with the cross-check in the same pass
    std::vector<features::Knn2> fwd;
    features::hamming_knn2_cross(query, train_, fwd, back);
    for (int i = 0; i < nq; ++i) {
      first[i] = fwd[i][0].trainIdx;
      d1[i] = fwd[i][0].distance;
      d2[i] = fwd[i][1].trainIdx < 0 ? 1e30f : fwd[i][1].distance;
    }
  } else {
    const int k = std::min(2, nt);
    cv::Mat idx(nq, k, CV_32S), dist(nq, k, CV_32F);
    flann_->knnSearch(query, idx, dist, k, cv::flann::SearchParams(options_.checks));
    std::vector<float> best_back(nt, 1e30f);
    for (int i = 0; i < nq; ++i) {
      first[i] = idx.at<int>(i, 0);
      // L2 FLANN returns squared distances; Hamming distances as they are.
      float a = dist.at<float>(i, 0), b = k > 1 ? dist.at<float>(i, 1) : 1e30f;
      if (!binary_) {
        a = std::sqrt(std::max(a, 0.f));
        b = k > 1 ? std::sqrt(std::max(b, 0.f)) : 1e30f;
      }
      d1[i] = a;
      d2[i] = b;
      if (first[i] >= 0 && first[i] < nt && a < best_back[first[i]]) {
        best_back[first[i]] = a;
        back[first[i]] = i;
      }
    }
  }
  for (int i = 0; i < nq; ++i) {
    const int j = first[i];
    if (j < 0 || j >= nt) continue;
    if (!(d1[i] < options_.ratio * d2[i])) continue;
    if (options_.cross_check && back[j] != i) continue;
    out.emplace_back(i, j, d1[i]);
  }
  return out;
}

}  // namespace sg::track
