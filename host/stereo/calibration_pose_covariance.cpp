#include "stereo/calibration_pose_covariance.hpp"

#include <opencv2/calib3d.hpp>

#include <Eigen/Dense>

#include <cmath>

#include "calib/calibration_parameters.hpp"

namespace sg::stereo {
namespace {

std::vector<cv::Point2d> normalised(const cv::Mat& K, const cv::Mat& D,
                                    const std::vector<cv::Point2d>& p) {
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12);
  std::vector<cv::Point2d> out;
  cv::undistortPoints(p, out, K, D, cv::noArray(), cv::noArray(), crit);
  return out;
}

// Midpoint of the left ray through nl and the right ray through nr (normalised coordinates).
cv::Vec3d midpoint(const calib::StereoCalibration& c, const cv::Point2d& nl,
                   const cv::Point2d& nr) {
  const cv::Matx33d Rt = cv::Matx33d(c.R).t();
  // Left ray from the origin; right ray from the right camera's centre -R^T T.
  const cv::Vec3d a(nl.x, nl.y, 1), o = -(Rt * cv::Vec3d(c.T)), b = Rt * cv::Vec3d(nr.x, nr.y, 1);
  const double aa = a.dot(a), ab = a.dot(b), bb = b.dot(b), ao = a.dot(o), bo = b.dot(o);
  const double den = aa * bb - ab * ab;
  if (std::abs(den) < 1e-15) return {0, 0, 0};
  const double s = (ao * bb - ab * bo) / den, t = (ab * ao - aa * bo) / den;
  return 0.5 * (a * s + (o + b * t));
}

std::vector<cv::Vec3d> triangulate_all(const calib::StereoCalibration& c,
                                       const std::vector<cv::Point2d>& left,
                                       const std::vector<cv::Point2d>& right) {
  const std::vector<cv::Point2d> nl = normalised(c.K1, c.D1, left),
                                 nr = normalised(c.K2, c.D2, right);
  std::vector<cv::Vec3d> X;
  for (size_t i = 0; i < nl.size(); ++i) X.push_back(midpoint(c, nl[i], nr[i]));
  return X;
}

// The rigid motion (w, v) with X + w x X + v closest to X' over all points (least squares).
Eigen::Matrix<double, 6, 1> rigid_response(const std::vector<cv::Vec3d>& X,
                                           const std::vector<cv::Vec3d>& Xp) {
  Eigen::MatrixXd A(3 * X.size(), 6);
  Eigen::VectorXd b(3 * X.size());
  for (size_t i = 0; i < X.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(3 * i);
    const cv::Vec3d& x = X[i];
    // w x X = -[X]x w
    A.block<3, 6>(k, 0) << 0, x[2], -x[1], 1, 0, 0, -x[2], 0, x[0], 0, 1, 0, x[1], -x[0], 0, 0, 0,
        1;
    const cv::Vec3d d = Xp[i] - x;
    b.segment<3>(k) << d[0], d[1], d[2];
  }
  return A.colPivHouseholderQr().solve(b);
}

}  // namespace

cv::Vec3d triangulate_raw(const calib::StereoCalibration& c, const cv::Point2d& left,
                          const cv::Point2d& right) {
  return triangulate_all(c, {left}, {right})[0];
}

cv::Matx66d calibration_pose_covariance(const calib::StereoCalibration& c,
                                        const std::vector<cv::Vec3d>& X) {
  cv::Matx66d out = cv::Matx66d::zeros();
  const int n = calib::parameter_count(c);
  const cv::Mat& S = c.parameter_covariance;
  if (S.rows != n || S.cols != n || X.size() < 3) return out;
  // The points' raw pixels through the calibration itself.
  const cv::Affine3d T_rl(cv::Matx33d(c.R), cv::Vec3d(c.T));
  std::vector<cv::Point3d> pl, pr;
  for (const cv::Vec3d& x : X) {
    pl.emplace_back(x);
    pr.emplace_back(T_rl * x);
  }
  std::vector<cv::Point2d> ul, ur;
  cv::projectPoints(pl, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), c.K1, c.D1, ul);
  cv::projectPoints(pr, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), c.K2, c.D2, ur);
  const cv::Mat p0 = calibration_parameters(c);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, n);
  // Forward differences from the unperturbed triangulation (a 1-sigma step: linear enough, and
  // half the cost of central differences: 1.3 ms for 24 parameters on the loaded 2-core VM).
  const Eigen::Matrix<double, 6, 1> base = rigid_response(X, triangulate_all(c, ul, ur));
  for (int j = 0; j < n; ++j) {
    const double h = std::sqrt(std::max(0.0, S.at<double>(j, j)));
    if (!(h > 0)) continue;
    cv::Mat p = p0.clone();
    p.at<double>(j) += h;
    const calib::StereoCalibration cp = calib::with_parameters(c, p);
    J.col(j) = (rigid_response(X, triangulate_all(cp, ul, ur)) - base) / h;
  }
  Eigen::MatrixXd Se(n, n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) Se(a, b) = S.at<double>(a, b);
  const Eigen::Matrix<double, 6, 6> C = J * Se * J.transpose();
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) out(a, b) = C(a, b);
  return out;
}

cv::Matx33d point_covariance(const cv::Matx66d& C, const cv::Vec3d& p) {
  cv::Matx33d Sw, Swv, Sv;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Sw(i, j) = C(i, j);
      Swv(i, j) = C(i, j + 3);
      Sv(i, j) = C(i + 3, j + 3);
    }
  const cv::Matx33d A(0, p[2], -p[1], -p[2], 0, p[0], p[1], -p[0], 0);  // -[p]x
  return A * Sw * A.t() + A * Swv + Swv.t() * A.t() + Sv;
}

}  // namespace sg::stereo
