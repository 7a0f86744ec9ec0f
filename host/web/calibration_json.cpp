#include "web/calibration_json.hpp"

namespace sg::web {
namespace {

nlohmann::json rows(const cv::Mat& m) {
  nlohmann::json a = nlohmann::json::array();
  if (m.empty()) return a;
  cv::Mat d;
  m.convertTo(d, CV_64F);
  for (int r = 0; r < d.rows; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < d.cols; ++c) row.push_back(d.at<double>(r, c));
    a.push_back(row);
  }
  return a;
}

}  // namespace

nlohmann::json calibration_json(const calib::StereoCalibration& c, const std::string& file) {
  nlohmann::json j = {{"file", file},
                      {"board", c.board},
                      {"image_size", {c.image_size.width, c.image_size.height}},
                      {"rms_left", c.rms_left},
                      {"rms_right", c.rms_right},
                      {"rms_stereo", c.rms_stereo},
                      {"K1", rows(c.K1)},
                      {"D1", rows(c.D1)},
                      {"K2", rows(c.K2)},
                      {"D2", rows(c.D2)},
                      {"R", rows(c.R)},
                      {"T", rows(c.T)},
                      {"per_view_errors", rows(c.per_view_errors)}};
  if (c.has_rectification()) {
    j["baseline_m"] = c.baseline();
    j["focal_px"] = c.rectified_focal();
  } else {
    j["baseline_m"] = nullptr;
    j["focal_px"] = nullptr;
  }
  return j;
}

nlohmann::json load_calibration_json(const std::string& file) {
  try {
    return calibration_json(calib::load_stereo_calibration(file), file);
  } catch (const std::exception& e) {
    return {{"file", file}, {"error", e.what()}};
  }
}

}  // namespace sg::web
