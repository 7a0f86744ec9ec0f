#include "station/station_pose.hpp"

#include <opencv2/core.hpp>

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace sg::station {

StationPose levelled_station(const Eigen::Vector3d& position, double hz_orientation) {
  StationPose p;
  p.position = position;
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(hz_orientation, Eigen::Vector3d::UnitZ()));
  return p;
}

StationPose load_station_pose(const std::string& path) {
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error("station file " + path + ": no such file");
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ))
      throw std::runtime_error("station file " + path + ": cannot open");
  } catch (const cv::Exception&) {
    throw std::runtime_error("station file " + path + ": not a YAML/JSON file");
  }
  auto numbers = [&](const char* key, size_t n) {
    std::vector<double> v;
    const cv::FileNode node = fs[key];
    if (!node.isSeq() || node.size() != n)
      throw std::runtime_error("station file " + path + ": '" + key + "' must be a list of " +
                               std::to_string(n) + " numbers");
    for (const auto& e : node) {
      if (!e.isReal() && !e.isInt())
        throw std::runtime_error("station file " + path + ": '" + key + "' holds a non-number");
      v.push_back(double(e));
    }
    return v;
  };
  const std::vector<double> p = numbers("position", 3);
  StationPose pose;
  pose.position = {p[0], p[1], p[2]};
  const bool has_rot = !fs["rotation"].empty();
  const bool has_hz = !fs["hz_orientation"].empty();
  if (has_rot && has_hz)
    throw std::runtime_error("station file " + path +
                             ": give either 'rotation' or 'hz_orientation', not both");
  if (has_hz) {
    const cv::FileNode n = fs["hz_orientation"];
    if (!n.isReal() && !n.isInt())
      throw std::runtime_error("station file " + path + ": 'hz_orientation' is not a number");
    pose = levelled_station(pose.position, double(n));
  } else if (has_rot) {
    const std::vector<double> q = numbers("rotation", 4);
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (std::fabs(norm - 1.0) > 1e-6)
      throw std::runtime_error("station file " + path +
                               ": 'rotation' is not a unit quaternion (norm " +
                               std::to_string(norm) + ")");
    pose.rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  }
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(pose.position[i]))
      throw std::runtime_error("station file " + path + ": 'position' is not finite");
  return pose;
}

}  // namespace sg::station
