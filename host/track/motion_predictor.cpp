#include "track/motion_predictor.hpp"

#include <algorithm>
#include <cmath>

namespace sg::track {

MotionPredictor::MotionPredictor(const PredictorOptions& options)
    : options_(options), kf_(4, 2, 0, CV_64F) {
  kf_.measurementMatrix = (cv::Mat_<double>(2, 4) << 1, 0, 0, 0, 0, 1, 0, 0);
  kf_.measurementNoiseCov =
      cv::Mat::eye(2, 2, CV_64F) * (options_.measurement_px * options_.measurement_px);
}

void MotionPredictor::set_transition(double dt) const {
  kf_.transitionMatrix =
      (cv::Mat_<double>(4, 4) << 1, 0, dt, 0, 0, 1, 0, dt, 0, 0, 1, 0, 0, 0, 0, 1);
  const double q = options_.accel_px_s2 * options_.accel_px_s2;
  const double a = q * dt * dt * dt / 3, b = q * dt * dt / 2, c = q * dt;
  kf_.processNoiseCov = (cv::Mat_<double>(4, 4) << a, 0, b, 0, 0, a, 0, b, b, 0, c, 0, 0, b, 0, c);
}

void MotionPredictor::reset(const cv::Point2f& centre, double t) {
  kf_.statePost = (cv::Mat_<double>(4, 1) << centre.x, centre.y, 0, 0);
  const double r = options_.measurement_px * options_.measurement_px;
  const double v = 1000.0 * 1000.0;  // (px/s)^2: the velocity is unknown at first
  kf_.errorCovPost = (cv::Mat_<double>(4, 4) << r, 0, 0, 0, 0, r, 0, 0, 0, 0, v, 0, 0, 0, 0, v);
  t_ = t;
  initialised_ = true;
}

Prediction MotionPredictor::predict(double t) const {
  Prediction p;
  const double dt = std::max(0.0, t - t_);
  set_transition(dt);
  const cv::Mat x = kf_.transitionMatrix * kf_.statePost;
  const cv::Mat P =
      kf_.transitionMatrix * kf_.errorCovPost * kf_.transitionMatrix.t() + kf_.processNoiseCov;
  p.centre = {static_cast<float>(x.at<double>(0)), static_cast<float>(x.at<double>(1))};
  p.velocity = {static_cast<float>(x.at<double>(2)), static_cast<float>(x.at<double>(3))};
  p.sigma = {static_cast<float>(std::sqrt(P.at<double>(0, 0))),
             static_cast<float>(std::sqrt(P.at<double>(1, 1)))};
  return p;
}

void MotionPredictor::update(const cv::Point2f& centre, double t) {
  if (!initialised_) {
    reset(centre, t);
    return;
  }
  set_transition(std::max(0.0, t - t_));
  kf_.predict();
  kf_.correct((cv::Mat_<double>(2, 1) << centre.x, centre.y));
  t_ = t;
}

}  // namespace sg::track
