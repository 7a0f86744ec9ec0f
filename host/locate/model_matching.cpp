// Stage 2 of locate: the left image's keypoints matched to the workpiece model (k-NN, Lowe's
// ratio test against the nearest neighbour on another face point).
#include <opencv2/features2d.hpp>

#include <stdexcept>
#include <string>

#include "features/matching.hpp"
#include "locate/locate_stages.hpp"

namespace sg::locate {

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
  for (const auto& k : knn) {
    if (k.empty()) continue;
    const cv::Point3f& best = model.object_points[static_cast<size_t>(k[0].trainIdx)];
    bool pass = true;
    for (size_t j = 1; j < k.size(); ++j) {
      const cv::Point3f d = model.object_points[static_cast<size_t>(k[j].trainIdx)] - best;
      if (d.dot(d) <= r2) continue;
      pass = k[0].distance < options.ratio * k[j].distance;
      break;
    }
    if (pass) out.push_back(k[0]);
  }
  return out;
}

}  // namespace sg::locate
