// Stage 2 of locate: the left image's keypoints matched to the workpiece model (k-NN, Lowe's
// ratio test against the nearest neighbour on another face point).
#include <opencv2/core/utility.hpp>
#include <opencv2/features2d.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "features/matching.hpp"
#include "locate/locate_stages.hpp"

namespace sg::locate {
namespace {

// The k nearest train rows of one binary query row by exhaustive search, nearest first (equal
// distances: the lower row first).
std::vector<cv::DMatch> exact_knn(const cv::Mat& train, const std::uint8_t* q, int query_idx,
                                  int k) {
  std::vector<cv::DMatch> best;
  best.reserve(static_cast<size_t>(k) + 1);
  int bound = std::numeric_limits<int>::max();  // the k-th distance once there are k
  for (int j = 0; j < train.rows; ++j) {
    const int d =
        features::hamming_distance_bounded(q, train.ptr<std::uint8_t>(j), train.cols, bound - 1);
    if (d >= bound) continue;
    const auto at = std::upper_bound(best.begin(), best.end(), d, [](int v, const cv::DMatch& m) {
      return static_cast<float>(v) < m.distance;
    });
    best.insert(at, cv::DMatch(query_idx, j, static_cast<float>(d)));
    if (static_cast<int>(best.size()) > k) best.pop_back();
    if (static_cast<int>(best.size()) == k) bound = static_cast<int>(best.back().distance);
  }
  return best;
}

}  // namespace

std::vector<cv::DMatch> match_to_model(const WorkpieceModel& model, const features::Features& image,
                                       int norm, const RecogniseOptions& options,
                                       cv::DescriptorMatcher* index) {
  std::vector<cv::DMatch> out;
  if (image.descriptors.empty() || model.descriptors.empty()) return out;
  if (image.descriptors.type() != model.descriptors.type() ||
      image.descriptors.cols != model.descriptors.cols)
    throw std::invalid_argument("locate: image descriptors do not fit the model's (" +
                                std::string(features::to_string(model.descriptor)) + ")");
  // k nearest neighbours; the ratio test is against the nearest one on ANOTHER face point (the
  // model holds each face point several times, once per simulated view).
  std::vector<std::vector<cv::DMatch>> knn;
  if (index) {
    index->knnMatch(image.descriptors, knn, options.knn);
  } else {
    cv::BFMatcher bf(norm);
    bf.knnMatch(image.descriptors, model.descriptors, knn, options.knn);
  }
  const double r2 = options.same_point_m * options.same_point_m;
  auto passes = [&](const std::vector<cv::DMatch>& k) {
    if (k.empty()) return false;
    const cv::Point3f& best = model.object_points[static_cast<size_t>(k[0].trainIdx)];
    for (size_t j = 1; j < k.size(); ++j) {
      const cv::Point3f d = model.object_points[static_cast<size_t>(k[j].trainIdx)] - best;
      if (d.dot(d) <= r2) continue;
      return k[0].distance < options.ratio * k[j].distance;
    }
    return true;
  };
  std::vector<int> passed;
  for (size_t i = 0; i < knn.size(); ++i)
    if (passes(knn[i])) passed.push_back(static_cast<int>(i));
  if (index && norm == cv::NORM_HAMMING) {
    // An index is approximate: the neighbours it misses are most often the farther ones, so its
    // second distance is too large and the ratio test passes matches that brute force turns
    // down (a report scene once got a pose 7.6 deg off that way). Every match it passes is
    // searched again exhaustively, which only these few of the rows cost: the result is a
    // subset of brute force's matches, the ones whose nearest neighbour the index found.
    cv::parallel_for_(cv::Range(0, static_cast<int>(passed.size())), [&](const cv::Range& r) {
      for (int i = r.start; i < r.end; ++i) {
        const int q = passed[static_cast<size_t>(i)];
        knn[static_cast<size_t>(q)] =
            exact_knn(model.descriptors, image.descriptors.ptr<std::uint8_t>(q), q, options.knn);
      }
    });
    passed.erase(std::remove_if(passed.begin(), passed.end(),
                                [&](int q) { return !passes(knn[static_cast<size_t>(q)]); }),
                 passed.end());
  }
  for (const int q : passed) out.push_back(knn[static_cast<size_t>(q)][0]);
  return out;
}

}  // namespace sg::locate
