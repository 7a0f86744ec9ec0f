#include "stereo/rectifier.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <stdexcept>

namespace sg::stereo {

Rectifier::Rectifier(const calib::StereoCalibration& calib) : calib_(calib) {
  if (!calib_.has_rectification()) calib::compute_rectification(calib_);
  cv::initUndistortRectifyMap(calib_.K1, calib_.D1, calib_.R1, calib_.P1, calib_.image_size,
                              CV_16SC2, map1l_, map2l_);
  cv::initUndistortRectifyMap(calib_.K2, calib_.D2, calib_.R2, calib_.P2, calib_.image_size,
                              CV_16SC2, map1r_, map2r_);
}

RectifiedPair Rectifier::rectify(const cv::Mat& left, const cv::Mat& right) const {
  if (left.size() != calib_.image_size || right.size() != calib_.image_size)
    throw std::invalid_argument("rectify: image size does not match the calibration's " +
                                std::to_string(calib_.image_size.width) + "x" +
                                std::to_string(calib_.image_size.height));
  RectifiedPair out;
  cv::remap(left, out.left, map1l_, map2l_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::remap(right, out.right, map1r_, map2r_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return out;
}

cv::Mat Rectifier::rectify_grey(Camera camera, const cv::Mat& image) const {
  return rectify_grey(camera, image, cv::Rect(0, 0, map1l_.cols, map1l_.rows));
}

cv::Mat Rectifier::rectify_grey(Camera camera, const cv::Mat& image, const cv::Rect& area) const {
  const cv::Mat& map1 = camera == Camera::left ? map1l_ : map1r_;
  const cv::Mat& map2 = camera == Camera::left ? map2l_ : map2r_;
  cv::Mat g = image;
  if (image.channels() == 3) cv::cvtColor(image, g, cv::COLOR_BGR2GRAY);
  const cv::Rect a = area & cv::Rect(0, 0, map1.cols, map1.rows);
  cv::Mat out;
  if (a.size() == map1.size()) {
    cv::remap(g, out, map1, map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    return out;
  }
  out = cv::Mat::zeros(map1.size(), CV_8UC1);
  if (!a.empty()) {
    cv::Mat part = out(a);  // remap writes into the part (same size and type)
    cv::remap(g, part, map1(a), map2(a), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  }
  return out;
}

namespace {
const cv::TermCriteria kUndistortCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50,
                                          1e-10);
}

std::vector<cv::Point2f> Rectifier::rectify_left_points(const std::vector<cv::Point2f>& raw) const {
  std::vector<cv::Point2f> out;
  if (raw.empty()) return out;
  cv::undistortPoints(raw, out, calib_.K1, calib_.D1, calib_.R1, calib_.P1, kUndistortCriteria);
  return out;
}

std::vector<cv::Point2f> Rectifier::rectify_right_points(
    const std::vector<cv::Point2f>& raw) const {
  std::vector<cv::Point2f> out;
  if (raw.empty()) return out;
  cv::undistortPoints(raw, out, calib_.K2, calib_.D2, calib_.R2, calib_.P2, kUndistortCriteria);
  return out;
}

std::vector<cv::Point2f> Rectifier::unrectify_left_points(
    const std::vector<cv::Point2f>& rect) const {
  std::vector<cv::Point2f> out;
  if (rect.empty()) return out;
  // Rectified pixel -> ray in the rectified frame -> left camera frame -> distorted pixel.
  const double f = calib_.P1.at<double>(0, 0), cx = calib_.P1.at<double>(0, 2),
               cy = calib_.P1.at<double>(1, 2);
  std::vector<cv::Point3d> rays;
  rays.reserve(rect.size());
  cv::Mat R1t = calib_.R1.t();
  for (const auto& p : rect) {
    cv::Mat ray = R1t * (cv::Mat_<double>(3, 1) << (p.x - cx) / f, (p.y - cy) / f, 1.0);
    rays.emplace_back(ray.at<double>(0), ray.at<double>(1), ray.at<double>(2));
  }
  std::vector<cv::Point2d> px;
  cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), calib_.K1, calib_.D1, px);
  out.assign(px.begin(), px.end());
  return out;
}

}  // namespace sg::stereo
