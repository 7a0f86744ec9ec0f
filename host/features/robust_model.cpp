#include "features/robust_model.hpp"

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <limits>

namespace sg::features {
namespace {

cv::UsacParams msac_params(const RobustOptions& o) {
  cv::UsacParams p;
  p.score = cv::SCORE_METHOD_MSAC;
  p.sampler = cv::SAMPLING_UNIFORM;
  p.loMethod = cv::LOCAL_OPTIM_INNER_LO;
  p.loIterations = 10;
  p.loSampleSize = 14;
  p.neighborsSearch = cv::NEIGH_GRID;
  p.isParallel = false;
  p.threshold = o.threshold_px;
  p.confidence = o.confidence;
  p.maxIterations = o.max_iterations;
  p.randomGeneratorState = o.seed;
  return p;
}

cv::Matx33d to_matx(const cv::Mat& m) {
  cv::Matx33d H = cv::Matx33d::eye();
  if (m.rows == 3 && m.cols == 3) {
    cv::Mat all(3, 3, CV_64F, H.val);
    m.convertTo(all, CV_64F);
  } else if (m.rows == 2 && m.cols == 3) {
    cv::Mat top(2, 3, CV_64F, H.val);
    m.convertTo(top, CV_64F);
  }
  return H;
}

}  // namespace

std::vector<double> transfer_errors(const std::vector<cv::Point2f>& p1,
                                    const std::vector<cv::Point2f>& p2, const cv::Matx33d& H) {
  std::vector<double> e(p1.size());
  for (size_t i = 0; i < p1.size(); ++i) {
    const cv::Vec3d q = H * cv::Vec3d(p1[i].x, p1[i].y, 1.0);
    if (std::abs(q[2]) < 1e-12) {
      e[i] = std::numeric_limits<double>::infinity();
      continue;
    }
    e[i] = std::hypot(q[0] / q[2] - p2[i].x, q[1] / q[2] - p2[i].y);
  }
  return e;
}

bool fit_least_squares(const std::vector<cv::Point2f>& p1, const std::vector<cv::Point2f>& p2,
                       Model model, cv::Matx33d& H) {
  const int n = static_cast<int>(p1.size());
  if (model == Model::homography) {
    if (n < 4) return false;
    const cv::Mat h = cv::findHomography(p1, p2, 0);  // DLT + Levenberg-Marquardt on all pairs
    if (h.empty()) return false;
    H = to_matx(h);
    return true;
  }
  if (n < 3) return false;
  // [x y 1 0 0 0; 0 0 0 x y 1] a = [x'; y']
  cv::Mat A(2 * n, 6, CV_64F, cv::Scalar(0)), b(2 * n, 1, CV_64F);
  for (int i = 0; i < n; ++i) {
    double* r0 = A.ptr<double>(2 * i);
    double* r1 = A.ptr<double>(2 * i + 1);
    r0[0] = r1[3] = p1[i].x;
    r0[1] = r1[4] = p1[i].y;
    r0[2] = r1[5] = 1.0;
    b.at<double>(2 * i) = p2[i].x;
    b.at<double>(2 * i + 1) = p2[i].y;
  }
  cv::Mat a;
  if (!cv::solve(A, b, a, cv::DECOMP_SVD)) return false;
  H = cv::Matx33d(a.at<double>(0), a.at<double>(1), a.at<double>(2), a.at<double>(3),
                  a.at<double>(4), a.at<double>(5), 0, 0, 1);
  return true;
}

ModelFit fit_model(const std::vector<cv::Point2f>& p1, const std::vector<cv::Point2f>& p2,
                   Model model, const RobustOptions& options) {
  ModelFit fit;
  const size_t need = model == Model::homography ? 4 : 3;
  fit.inlier.assign(p1.size(), 0);
  if (p1.size() != p2.size() || p1.size() < need) return fit;
  cv::Mat mask;
  cv::Mat m;
  try {
    m = model == Model::homography ? cv::findHomography(p1, p2, mask, msac_params(options))
                                   : cv::estimateAffine2D(p1, p2, mask, msac_params(options));
  } catch (const cv::Exception&) {
    return fit;  // degenerate sample sets
  }
  if (m.empty() || mask.empty()) return fit;
  std::vector<cv::Point2f> in1, in2;
  for (size_t i = 0; i < p1.size(); ++i)
    if (mask.at<std::uint8_t>(static_cast<int>(i))) {
      in1.push_back(p1[i]);
      in2.push_back(p2[i]);
    }
  cv::Matx33d H = to_matx(m);
  cv::Matx33d refined;
  if (fit_least_squares(in1, in2, model, refined)) H = refined;
  // The inliers of the refined model.
  const std::vector<double> e = transfer_errors(p1, p2, H);
  for (size_t i = 0; i < e.size(); ++i) {
    fit.inlier[i] = e[i] < options.threshold_px ? 1 : 0;
    fit.inliers += fit.inlier[i];
  }
  fit.H = H;
  fit.ok = fit.inliers >= static_cast<int>(need);
  return fit;
}

}  // namespace sg::features
