#include "stereo/triangulate.hpp"

#include <opencv2/calib3d.hpp>

#include <stdexcept>

namespace sg::stereo {

RectifiedRig::RectifiedRig(const calib::StereoCalibration& calib) {
  calib::StereoCalibration c = calib;
  if (!c.has_rectification()) calib::compute_rectification(c);
  f_ = c.P1.at<double>(0, 0);
  cx_ = c.P1.at<double>(0, 2);
  cy_ = c.P1.at<double>(1, 2);
  b_ = c.baseline();
  R1t_ = cv::Matx33d(c.R1).t();
}

RectifiedRig::RectifiedRig(double focal_px, double cx, double cy, double baseline_m)
    : f_(focal_px), cx_(cx), cy_(cy), b_(baseline_m) {}

Triangulated RectifiedRig::triangulate(double xl, double yl, double d, double sigma_d) const {
  Triangulated t;
  if (!(d > 0)) return t;
  const cv::Vec3d pr(b_ * (xl - cx_) / d, b_ * (yl - cy_) / d, f_ * b_ / d);
  const cv::Vec3d pl = R1t_ * pr;
  t.p = {pl[0], pl[1], pl[2]};
  t.sigma_z = pr[2] * pr[2] / (f_ * b_) * sigma_d;
  t.valid = true;
  return t;
}

std::vector<Triangulated> triangulate_points(const calib::StereoCalibration& calib,
                                             const std::vector<cv::Point2f>& left_raw,
                                             const std::vector<cv::Point2f>& right_raw,
                                             double sigma_d) {
  if (left_raw.size() != right_raw.size())
    throw std::invalid_argument("triangulate: left and right point counts differ");
  std::vector<Triangulated> out(left_raw.size());
  if (left_raw.empty()) return out;
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-10);
  std::vector<cv::Point2d> nl, nr, ldbl(left_raw.begin(), left_raw.end()),
      rdbl(right_raw.begin(), right_raw.end());
  cv::undistortPoints(ldbl, nl, calib.K1, calib.D1, cv::noArray(), cv::noArray(), crit);
  cv::undistortPoints(rdbl, nr, calib.K2, calib.D2, cv::noArray(), cv::noArray(), crit);
  cv::Mat P1 = cv::Mat::eye(3, 4, CV_64F), P2(3, 4, CV_64F);
  calib.R.copyTo(P2(cv::Rect(0, 0, 3, 3)));
  calib.T.reshape(1, 3).copyTo(P2(cv::Rect(3, 0, 1, 3)));
  cv::Mat X;
  cv::triangulatePoints(P1, P2, nl, nr, X);
  X.convertTo(X, CV_64F);
  const double fb = calib.K1.at<double>(0, 0) * cv::norm(calib.T);
  for (int i = 0; i < X.cols; ++i) {
    const double w = X.at<double>(3, i);
    Triangulated& t = out[static_cast<size_t>(i)];
    if (std::abs(w) < 1e-12) continue;
    t.p = {X.at<double>(0, i) / w, X.at<double>(1, i) / w, X.at<double>(2, i) / w};
    t.valid = t.p.z > 0;
    t.sigma_z = t.p.z * t.p.z / fb * sigma_d;
  }
  return out;
}

}  // namespace sg::stereo
