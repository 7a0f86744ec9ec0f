// Where the target will be in the next frame: a constant-velocity Kalman filter of its centre
// (cv::KalmanFilter, state x, y, vx, vy in pixels and pixels per second, white-acceleration
// process noise), advanced by each frame's own time step.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>

namespace sg::track {

struct PredictorOptions {
  double accel_px_s2 = 2000;    // process noise: spectral density of the acceleration (px/s^2)
  double measurement_px = 0.5;  // standard deviation of a detected centre
};

struct Prediction {
  cv::Point2f centre;    // px
  cv::Point2f velocity;  // px/s
  cv::Point2f sigma;     // standard deviation of the predicted centre (px)
};

class MotionPredictor {
 public:
  explicit MotionPredictor(const PredictorOptions& options = {});

  bool initialised() const { return initialised_; }
  // Starts over at a detected centre with zero velocity (and a velocity uncertainty that the
  // first frames settle).
  void reset(const cv::Point2f& centre, double t);
  // The state at time t (not stored: predict() may be called for any t >= the last update).
  Prediction predict(double t) const;
  // Advances to time t and corrects with the detected centre.
  void update(const cv::Point2f& centre, double t);

 private:
  void set_transition(double dt) const;
  PredictorOptions options_;
  mutable cv::KalmanFilter kf_;
  double t_ = 0;
  bool initialised_ = false;
};

}  // namespace sg::track
