#include "stereo/calibration_pose_covariance.hpp"

#include <opencv2/calib3d.hpp>

#include <Eigen/Dense>

#include <cmath>

#include "calib/calibration_parameters.hpp"

namespace sg::stereo {
namespace {

cv::Point2d normalised(const cv::Mat& K, const cv::Mat& D, const cv::Point2d& p) {
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12);
  std::vector<cv::Point2d> in{p}, out;
  cv::undistortPoints(in, out, K, D, cv::noArray(), cv::noArray(), crit);
  return out[0];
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
  const cv::Point2d nl = normalised(c.K1, c.D1, left), nr = normalised(c.K2, c.D2, right);
  const cv::Matx33d Rt = cv::Matx33d(c.R).t();
  // Left ray from the origin; right ray from the right camera's centre -R^T T.
  const cv::Vec3d a(nl.x, nl.y, 1), o = -(Rt * cv::Vec3d(c.T)), b = Rt * cv::Vec3d(nr.x, nr.y, 1);
  const double aa = a.dot(a), ab = a.dot(b), bb = b.dot(b), ao = a.dot(o), bo = b.dot(o);
  const double den = aa * bb - ab * ab;
  if (std::abs(den) < 1e-15) return {0, 0, 0};
  const double s = (ao * bb - ab * bo) / den, t = (ab * ao - aa * bo) / den;
  return 0.5 * (a * s + (o + b * t));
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
  for (int j = 0; j < n; ++j) {
    const double h = std::sqrt(std::max(0.0, S.at<double>(j, j)));
    if (!(h > 0)) continue;
    Eigen::Matrix<double, 6, 1> resp[2];
    for (int side = 0; side < 2; ++side) {
      cv::Mat p = p0.clone();
      p.at<double>(j) += side ? -h : h;
      const calib::StereoCalibration cp = calib::with_parameters(c, p);
      std::vector<cv::Vec3d> Xp;
      for (size_t i = 0; i < X.size(); ++i) Xp.push_back(triangulate_raw(cp, ul[i], ur[i]));
      resp[side] = rigid_response(X, Xp);
    }
    J.col(j) = (resp[0] - resp[1]) / (2 * h);
  }
  Eigen::MatrixXd Se(n, n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) Se(a, b) = S.at<double>(a, b);
  const Eigen::Matrix<double, 6, 6> C = J * Se * J.transpose();
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) out(a, b) = C(a, b);
  return out;
}

}  // namespace sg::stereo
