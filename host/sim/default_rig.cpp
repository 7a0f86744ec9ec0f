#include "sim/default_rig.hpp"

#include <opencv2/calib3d.hpp>

namespace sg::sim {

calib::StereoCalibration default_rig() {
  const cv::Mat K1 = (cv::Mat_<double>(3, 3) << 620.0, 0, 322.5, 0, 619.0, 241.0, 0, 0, 1);
  const cv::Mat K2 = (cv::Mat_<double>(3, 3) << 617.0, 0, 318.0, 0, 616.5, 238.5, 0, 0, 1);
  const cv::Mat D1 = (cv::Mat_<double>(1, 5) << -0.18, 0.06, 0.0008, -0.0005, 0.0);
  const cv::Mat D2 = (cv::Mat_<double>(1, 5) << -0.17, 0.055, -0.0006, 0.0004, 0.0);
  cv::Mat R;
  cv::Rodrigues(cv::Vec3d(0.004, -0.012, 0.002), R);
  const cv::Mat T = (cv::Mat_<double>(3, 1) << -0.06, 0.0004, -0.0003);
  calib::StereoCalibration c = calib::make_stereo_calibration({640, 480}, K1, D1, K2, D2, R, T);
  c.board = "simulated rig (true values)";
  return c;
}

}  // namespace sg::sim
