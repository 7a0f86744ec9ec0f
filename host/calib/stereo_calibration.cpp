#include "calib/stereo_calibration.hpp"

#include "calib/calibration_parameters.hpp"

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <stdexcept>

namespace sg::calib {
namespace {

cv::Mat skew(const cv::Mat& t) {
  const double x = t.at<double>(0), y = t.at<double>(1), z = t.at<double>(2);
  return (cv::Mat_<double>(3, 3) << 0, -z, y, z, 0, -x, -y, x, 0);
}

[[noreturn]] void bad(const std::string& path, const std::string& what) {
  throw std::runtime_error("calibration " + path + ": " + what);
}

cv::Mat read_mat(const cv::FileStorage& fs, const std::string& path, const char* key, int rows,
                 int cols, bool required) {
  cv::FileNode n = fs[key];
  if (n.empty()) {
    if (required) bad(path, std::string("missing key '") + key + "'");
    return {};
  }
  cv::Mat m;
  try {
    n >> m;
  } catch (const cv::Exception&) {
    bad(path, std::string("key '") + key + "' is not a matrix");
  }
  if (m.empty()) bad(path, std::string("key '") + key + "' is not a matrix");
  m.convertTo(m, CV_64F);
  if (rows > 0 && m.rows != rows) bad(path, std::string("key '") + key + "' has wrong size");
  if (cols > 0 && m.cols != cols) bad(path, std::string("key '") + key + "' has wrong size");
  if (cv::checkRange(m) == false) bad(path, std::string("key '") + key + "' is not finite");
  return m;
}

}  // namespace

double StereoCalibration::rectified_focal() const {
  return P1.empty() ? 0.0 : P1.at<double>(0, 0);
}

double StereoCalibration::baseline() const {
  if (P2.empty()) return cv::norm(T);
  return std::abs(P2.at<double>(0, 3) / P2.at<double>(0, 0));
}

void compute_rectification(StereoCalibration& c, double alpha) {
  cv::stereoRectify(c.K1, c.D1, c.K2, c.D2, c.image_size, c.R, c.T, c.R1, c.R2, c.P1, c.P2, c.Q,
                    cv::CALIB_ZERO_DISPARITY, alpha, c.image_size);
}

StereoCalibration make_stereo_calibration(cv::Size image_size, const cv::Mat& K1, const cv::Mat& D1,
                                          const cv::Mat& K2, const cv::Mat& D2, const cv::Mat& R,
                                          const cv::Mat& T) {
  StereoCalibration c;
  c.image_size = image_size;
  K1.convertTo(c.K1, CV_64F);
  D1.convertTo(c.D1, CV_64F);
  K2.convertTo(c.K2, CV_64F);
  D2.convertTo(c.D2, CV_64F);
  R.convertTo(c.R, CV_64F);
  T.convertTo(c.T, CV_64F);
  c.T = c.T.reshape(1, 3);
  c.E = skew(c.T) * c.R;
  c.F = c.K2.inv().t() * c.E * c.K1.inv();
  c.F /= c.F.at<double>(2, 2);
  compute_rectification(c);
  return c;
}

StereoCalibration load_stereo_calibration(const std::string& path) {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) bad(path, "cannot open or parse the file");
  } catch (const cv::Exception&) {
    bad(path, "cannot parse the file (corrupt YAML)");
  }
  StereoCalibration c;
  try {
    if (fs["image_width"].empty() || fs["image_height"].empty())
      bad(path, "missing key 'image_width' or 'image_height'");
    c.image_size = {static_cast<int>(fs["image_width"]), static_cast<int>(fs["image_height"])};
    if (c.image_size.width <= 0 || c.image_size.height <= 0) bad(path, "bad image size");
    c.K1 = read_mat(fs, path, "K1", 3, 3, true);
    c.D1 = read_mat(fs, path, "D1", 0, 0, true).reshape(1, 1);
    c.K2 = read_mat(fs, path, "K2", 3, 3, true);
    c.D2 = read_mat(fs, path, "D2", 0, 0, true).reshape(1, 1);
    c.R = read_mat(fs, path, "R", 3, 3, true);
    c.T = read_mat(fs, path, "T", 0, 0, true);
    if (c.T.total() != 3) bad(path, "key 'T' has wrong size");
    c.T = c.T.reshape(1, 3);
    c.E = read_mat(fs, path, "E", 3, 3, false);
    c.F = read_mat(fs, path, "F", 3, 3, false);
    c.R1 = read_mat(fs, path, "R1", 3, 3, false);
    c.R2 = read_mat(fs, path, "R2", 3, 3, false);
    c.P1 = read_mat(fs, path, "P1", 3, 4, false);
    c.P2 = read_mat(fs, path, "P2", 3, 4, false);
    c.Q = read_mat(fs, path, "Q", 4, 4, false);
    c.per_view_errors = read_mat(fs, path, "per_view_errors", 0, 0, false);
    if (!fs["rms_left"].empty()) c.rms_left = static_cast<double>(fs["rms_left"]);
    if (!fs["rms_right"].empty()) c.rms_right = static_cast<double>(fs["rms_right"]);
    if (!fs["rms_stereo"].empty()) c.rms_stereo = static_cast<double>(fs["rms_stereo"]);
    if (!fs["board"].empty()) c.board = static_cast<std::string>(fs["board"]);
    c.parameter_covariance = read_mat(fs, path, "parameter_covariance", 0, 0, false);
  } catch (const cv::Exception& e) {
    bad(path, "unreadable content");
  }
  if (cv::norm(c.T) <= 0) bad(path, "baseline T is zero");
  if (c.E.empty()) c.E = skew(c.T) * c.R;
  if (c.F.empty()) {
    c.F = c.K2.inv().t() * c.E * c.K1.inv();
    c.F /= c.F.at<double>(2, 2);
  }
  const int n = parameter_count(c);
  if (!c.parameter_covariance.empty() &&
      (c.parameter_covariance.rows != n || c.parameter_covariance.cols != n))
    bad(path, "key 'parameter_covariance' is " + std::to_string(c.parameter_covariance.rows) + "x" +
                  std::to_string(c.parameter_covariance.cols) + " but D1 and D2 make " +
                  std::to_string(n) + " parameters");
  if (c.R1.empty() || c.R2.empty() || c.P1.empty() || c.P2.empty() || c.Q.empty())
    compute_rectification(c);
  return c;
}

void save_stereo_calibration(const std::string& path, const StereoCalibration& c) {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::WRITE))
      throw std::runtime_error("calibration " + path + ": cannot write the file");
  } catch (const cv::Exception&) {
    throw std::runtime_error("calibration " + path + ": cannot write the file");
  }
  write_stereo_calibration(fs, c);
}

void write_stereo_calibration(cv::FileStorage& fs, const StereoCalibration& c) {
  fs << "image_width" << c.image_size.width << "image_height" << c.image_size.height;
  fs << "K1" << c.K1 << "D1" << c.D1 << "K2" << c.K2 << "D2" << c.D2;
  fs << "R" << c.R << "T" << c.T << "E" << c.E << "F" << c.F;
  fs << "R1" << c.R1 << "R2" << c.R2 << "P1" << c.P1 << "P2" << c.P2 << "Q" << c.Q;
  fs << "rms_left" << c.rms_left << "rms_right" << c.rms_right << "rms_stereo" << c.rms_stereo;
  if (!c.per_view_errors.empty()) fs << "per_view_errors" << c.per_view_errors;
  fs << "board" << c.board;
  if (!c.parameter_covariance.empty()) {
    fs << "parameter_covariance" << c.parameter_covariance;
    std::string names;
    for (const std::string& n : parameter_names(c)) names += (names.empty() ? "" : " ") + n;
    fs << "parameter_names" << names;
  }
}

}  // namespace sg::calib
