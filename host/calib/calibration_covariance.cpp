#include "calib/calibration_covariance.hpp"

#include <opencv2/calib3d.hpp>

#include <Eigen/Dense>

#include <stdexcept>

#include "calib/calibration_parameters.hpp"

namespace sg::calib {
namespace {

// Residuals (projection - observed, px) of one view: left then right, x and y interleaved.
Eigen::VectorXd view_residuals(const StereoCalibration& c, const StereoBoardView& v,
                               const cv::Vec3d& rv, const cv::Vec3d& tv) {
  const std::vector<cv::Point3d> obj(v.object.begin(), v.object.end());
  std::vector<cv::Point2d> pl, pr;
  cv::projectPoints(obj, rv, tv, c.K1, c.D1, pl);
  cv::Matx33d Rb;
  cv::Rodrigues(rv, Rb);
  const cv::Matx33d R(c.R);
  cv::Vec3d rr;
  cv::Rodrigues(R * Rb, rr);
  const cv::Vec3d tr = R * tv + cv::Vec3d(c.T);
  cv::projectPoints(obj, rr, tr, c.K2, c.D2, pr);
  const size_t n = v.object.size();
  Eigen::VectorXd r(static_cast<Eigen::Index>(4 * n));
  for (size_t i = 0; i < n; ++i) {
    const auto k = static_cast<Eigen::Index>(2 * i);
    r[k] = pl[i].x - v.left[i].x;
    r[k + 1] = pl[i].y - v.left[i].y;
    r[static_cast<Eigen::Index>(2 * n) + k] = pr[i].x - v.right[i].x;
    r[static_cast<Eigen::Index>(2 * n) + k + 1] = pr[i].y - v.right[i].y;
  }
  return r;
}

}  // namespace

cv::Mat calibration_covariance(const StereoCalibration& c,
                               const std::vector<StereoBoardView>& views, int camera_flags) {
  if (views.size() < 3)
    throw std::invalid_argument("calibration covariance: " + std::to_string(views.size()) +
                                " views (need 3)");
  const int n = parameter_count(c);
  const std::vector<int> free = free_parameters(c, camera_flags);
  const cv::Mat p0 = calibration_parameters(c);
  Eigen::MatrixXd Ncc = Eigen::MatrixXd::Zero(n, n);
  double ssr = 0;
  long m = 0;
  for (const StereoBoardView& v : views) {
    if (v.left.size() != v.object.size() || v.right.size() != v.object.size())
      throw std::invalid_argument("calibration covariance: a view's corner lists differ in length");
    if (v.object.size() < 4) continue;
    cv::Vec3d rv, tv;
    cv::solvePnP(v.object, v.left, c.K1, c.D1, rv, tv);
    const Eigen::VectorXd r0 = view_residuals(c, v, rv, tv);
    ssr += r0.squaredNorm();
    m += r0.size();
    // Central differences: the calibration's parameters, then the board pose.
    Eigen::MatrixXd Jc = Eigen::MatrixXd::Zero(r0.size(), n), Jv(r0.size(), 6);
    for (int j = 0; j < n; ++j) {
      if (!free[static_cast<size_t>(j)]) continue;
      const double h = std::max(1e-7, std::abs(p0.at<double>(j)) * 1e-6);
      cv::Mat pp = p0.clone(), pm = p0.clone();
      pp.at<double>(j) += h;
      pm.at<double>(j) -= h;
      Jc.col(j) = (view_residuals(with_parameters(c, pp), v, rv, tv) -
                   view_residuals(with_parameters(c, pm), v, rv, tv)) /
                  (2 * h);
    }
    for (int j = 0; j < 6; ++j) {
      cv::Vec3d rp = rv, rm = rv, tp = tv, tm = tv;
      const double h = j < 3 ? 1e-7 : 1e-8;
      (j < 3 ? rp[j] : tp[j - 3]) += h;
      (j < 3 ? rm[j] : tm[j - 3]) -= h;
      Jv.col(j) = (view_residuals(c, v, rp, tp) - view_residuals(c, v, rm, tm)) / (2 * h);
    }
    // Schur complement: the board pose eliminated.
    const Eigen::Matrix<double, 6, 6> Nvv = Jv.transpose() * Jv;
    const Eigen::MatrixXd Ncv = Jc.transpose() * Jv;
    Ncc += Jc.transpose() * Jc - Ncv * Nvv.ldlt().solve(Ncv.transpose());
  }
  int nfree = 0;
  for (int f : free) nfree += f;
  const long dof = m - nfree - 6 * static_cast<long>(views.size());
  const double s2 = dof > 0 ? ssr / static_cast<double>(dof) : 0.0;
  // Only the free parameters: the fixed ones keep zero rows and columns.
  std::vector<int> idx;
  for (int j = 0; j < n; ++j)
    if (free[static_cast<size_t>(j)]) idx.push_back(j);
  Eigen::MatrixXd Nf(idx.size(), idx.size());
  for (size_t a = 0; a < idx.size(); ++a)
    for (size_t b = 0; b < idx.size(); ++b) Nf(a, b) = Ncc(idx[a], idx[b]);
  const Eigen::MatrixXd Cf = Nf.ldlt().solve(Eigen::MatrixXd::Identity(Nf.rows(), Nf.cols())) * s2;
  cv::Mat cov = cv::Mat::zeros(n, n, CV_64F);
  for (size_t a = 0; a < idx.size(); ++a)
    for (size_t b = 0; b < idx.size(); ++b) cov.at<double>(idx[a], idx[b]) = Cf(a, b);
  return cov;
}

}  // namespace sg::calib
