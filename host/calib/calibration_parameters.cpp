#include "calib/calibration_parameters.hpp"

#include <opencv2/calib3d.hpp>

#include <stdexcept>

namespace sg::calib {
namespace {

int distortion_count(const cv::Mat& D) {
  return static_cast<int>(D.total());
}

}  // namespace

int parameter_count(const StereoCalibration& c) {
  return 8 + distortion_count(c.D1) + distortion_count(c.D2) + 6;
}

std::vector<std::string> parameter_names(const StereoCalibration& c) {
  std::vector<std::string> n;
  for (int cam = 1; cam <= 2; ++cam) {
    const std::string s = std::to_string(cam);
    for (const char* k : {"fx", "fy", "cx", "cy"}) n.push_back(k + s);
    for (int i = 0; i < distortion_count(cam == 1 ? c.D1 : c.D2); ++i)
      n.push_back("D" + s + "[" + std::to_string(i) + "]");
  }
  for (const char* k : {"rx", "ry", "rz", "tx", "ty", "tz"}) n.emplace_back(k);
  return n;
}

cv::Mat calibration_parameters(const StereoCalibration& c) {
  std::vector<double> p;
  for (int cam = 0; cam < 2; ++cam) {
    const cv::Mat& K = cam ? c.K2 : c.K1;
    const cv::Mat& D = cam ? c.D2 : c.D1;
    p.insert(p.end(),
             {K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2)});
    for (int i = 0; i < distortion_count(D); ++i) p.push_back(D.at<double>(i));
  }
  cv::Vec3d r;
  cv::Rodrigues(c.R, r);
  p.insert(p.end(), {r[0], r[1], r[2], c.T.at<double>(0), c.T.at<double>(1), c.T.at<double>(2)});
  return cv::Mat(p, true);
}

StereoCalibration with_parameters(const StereoCalibration& c, const cv::Mat& pm) {
  if (static_cast<int>(pm.total()) != parameter_count(c))
    throw std::invalid_argument("calibration parameters: " + std::to_string(pm.total()) +
                                " values for " + std::to_string(parameter_count(c)) +
                                " parameters");
  cv::Mat p;
  pm.reshape(1, static_cast<int>(pm.total())).convertTo(p, CV_64F);
  StereoCalibration o = c;
  int k = 0;
  for (int cam = 0; cam < 2; ++cam) {
    cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
    K.at<double>(0, 0) = p.at<double>(k++);
    K.at<double>(1, 1) = p.at<double>(k++);
    K.at<double>(0, 2) = p.at<double>(k++);
    K.at<double>(1, 2) = p.at<double>(k++);
    cv::Mat D(1, distortion_count(cam ? c.D2 : c.D1), CV_64F);
    for (int i = 0; i < D.cols; ++i) D.at<double>(i) = p.at<double>(k++);
    (cam ? o.K2 : o.K1) = K;
    (cam ? o.D2 : o.D1) = D;
  }
  const cv::Vec3d r(p.at<double>(k), p.at<double>(k + 1), p.at<double>(k + 2));
  cv::Rodrigues(r, o.R);
  o.T = (cv::Mat_<double>(3, 1) << p.at<double>(k + 3), p.at<double>(k + 4), p.at<double>(k + 5));
  return o;
}

std::vector<int> free_parameters(const StereoCalibration& c, int flags) {
  std::vector<int> f;
  for (int cam = 0; cam < 2; ++cam) {
    const bool fix_pp = flags & cv::CALIB_FIX_PRINCIPAL_POINT;
    const bool fix_f = flags & cv::CALIB_FIX_FOCAL_LENGTH;
    f.insert(f.end(), {!fix_f, !fix_f, !fix_pp, !fix_pp});
    const int n = distortion_count(cam ? c.D2 : c.D1);
    // OpenCV's order: k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4 tx ty.
    const int fix_k[6] = {cv::CALIB_FIX_K1, cv::CALIB_FIX_K2, cv::CALIB_FIX_K3,
                          cv::CALIB_FIX_K4, cv::CALIB_FIX_K5, cv::CALIB_FIX_K6};
    const int k_index[6] = {0, 1, 4, 5, 6, 7};
    std::vector<int> d(static_cast<size_t>(n), 1);
    for (int i = 0; i < 6; ++i)
      if ((flags & fix_k[i]) && k_index[i] < n) d[static_cast<size_t>(k_index[i])] = 0;
    if (flags & cv::CALIB_ZERO_TANGENT_DIST)
      for (int i : {2, 3})
        if (i < n) d[static_cast<size_t>(i)] = 0;
    f.insert(f.end(), d.begin(), d.end());
  }
  f.insert(f.end(), 6, 1);
  return f;
}

}  // namespace sg::calib
