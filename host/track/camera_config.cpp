#include "track/camera_config.hpp"

#include <opencv2/core/persistence.hpp>

#include <filesystem>
#include <numbers>
#include <stdexcept>

namespace sg::track {

CameraConfig load_camera_config(const std::string& path) {
  if (!std::filesystem::exists(path)) throw std::runtime_error("camera file not found: " + path);
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception&) {
  }
  if (!fs.isOpened()) throw std::runtime_error("camera file " + path + " is not readable YAML");
  CameraConfig c;
  try {
    if (!fs["socket"].empty()) {
      c.socket = static_cast<std::string>(fs["socket"]);
      std::filesystem::path p(c.socket);
      if (p.is_relative()) c.socket = (std::filesystem::path(path).parent_path() / p).string();
    }
    if (!fs["image_size"].empty()) fs["image_size"] >> c.image_size;
    const double deg = std::numbers::pi / 180;
    if (const cv::FileNode n = fs["nominal"]; !n.empty()) {
      std::vector<double> off;
      n["offset_m"] >> off;
      if (off.size() != 3)
        throw std::runtime_error("camera file " + path + ": nominal.offset_m needs 3 numbers");
      const double fh = n["fov_h_deg"].empty() ? 0.0 : static_cast<double>(n["fov_h_deg"]);
      const double fv = n["fov_v_deg"].empty() ? 0.0 : static_cast<double>(n["fov_v_deg"]);
      if (!(fh > 0 && fh < 180 && fv > 0 && fv < 180))
        throw std::runtime_error("camera file " + path +
                                 ": nominal.fov_h_deg / fov_v_deg must be in (0, 180)");
      c.exact = camera_from_fov(c.image_size, fh * deg, fv * deg, {off[0], off[1], off[2]});
    }
    if (const cv::FileNode n = fs["exact"]; !n.empty()) {
      ExactCameraModel m;
      m.image_size = c.image_size;
      cv::Mat K, D, R;
      std::vector<double> off;
      n["camera_matrix"] >> K;
      n["distortion"] >> D;
      n["rotation"] >> R;
      n["offset_m"] >> off;
      if (K.rows != 3 || K.cols != 3 || D.total() != 5 || R.rows != 3 || R.cols != 3 ||
          off.size() != 3)
        throw std::runtime_error(
            "camera file " + path +
            ": exact needs camera_matrix 3x3, distortion 1x5, rotation 3x3, offset_m [3]");
      K.convertTo(K, CV_64F);
      D.convertTo(D, CV_64F);
      R.convertTo(R, CV_64F);
      m.K = cv::Matx33d(K);
      for (int i = 0; i < 5; ++i) m.D[i] = D.at<double>(i);
      m.R_tel_cam = cv::Matx33d(R);
      m.offset = {off[0], off[1], off[2]};
      c.exact = m;
    }
    if (const cv::FileNode n = fs["linear"]; !n.empty()) {
      LinearCameraModel l;
      l.rad_per_px = static_cast<double>(n["rad_per_px"]);
      l.k_h = static_cast<double>(n["k_h_px"]);
      l.k_v = static_cast<double>(n["k_v_px"]);
      std::vector<double> ctr;
      n["centre_px"] >> ctr;
      l.centre = ctr.size() == 2
                     ? cv::Point2d(ctr[0], ctr[1])
                     : cv::Point2d(0.5 * (c.image_size.width - 1), 0.5 * (c.image_size.height - 1));
      if (!(l.rad_per_px > 0))
        throw std::runtime_error("camera file " + path + ": linear.rad_per_px must be > 0");
      c.linear = l;
    }
  } catch (const cv::Exception& e) {
    throw std::runtime_error("camera file " + path + ": malformed (" + e.err + ")");
  }
  if (!c.exact && !c.linear)
    throw std::runtime_error("camera file " + path + ": needs 'exact', 'nominal' or 'linear'");
  return c;
}

void save_camera_config(const std::string& path, const CameraConfig& c, const LinearFit* lf,
                        const ExactFit* ef, double distance_m) {
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::WRITE);
  } catch (const cv::Exception&) {
  }
  if (!fs.isOpened()) throw std::runtime_error("cannot write camera file " + path);
  if (!c.socket.empty()) fs << "socket" << c.socket;
  fs << "image_size" << c.image_size;
  if (distance_m > 0) fs << "calibration_distance_m" << distance_m;
  if (c.linear) {
    const LinearCameraModel& l = *c.linear;
    fs << "linear"
       << "{";
    fs << "rad_per_px" << l.rad_per_px << "px_per_rad" << l.px_per_rad() << "k_h_px" << l.k_h
       << "k_v_px" << l.k_v << "centre_px" << std::vector<double>{l.centre.x, l.centre.y};
    if (lf)
      fs << "sigma_rad_per_px" << lf->sigma_rad_per_px << "sigma_k_h_px" << lf->sigma_k_h
         << "sigma_k_v_px" << lf->sigma_k_v << "rms_px" << lf->rms_px << "max_px" << lf->max_px;
    fs << "}";
  }
  if (c.exact) {
    const ExactCameraModel& m = *c.exact;
    fs << "exact"
       << "{";
    fs << "camera_matrix" << cv::Mat(m.K) << "distortion" << cv::Mat(m.D).t() << "rotation"
       << cv::Mat(m.R_tel_cam) << "offset_m"
       << std::vector<double>{m.offset[0], m.offset[1], m.offset[2]};
    if (ef)
      fs << "sigma_fx_px" << ef->sigma_fx << "sigma_fy_px" << ef->sigma_fy << "sigma_k1"
         << ef->sigma_k1 << "sigma_rotation_rad"
         << std::vector<double>{ef->sigma_rotation[0], ef->sigma_rotation[1], ef->sigma_rotation[2]}
         << "rms_px" << ef->rms_px << "max_px" << ef->max_px;
    fs << "}";
  }
}

std::optional<PointingOffset> pixel_offset(const CameraConfig& c, double hz, double v,
                                           const cv::Point2d& pixel, double s) {
  if (c.exact) return exact_offset(*c.exact, hz, v, pixel, s);
  return linear_offset(*c.linear, pixel);
}

}  // namespace sg::track
