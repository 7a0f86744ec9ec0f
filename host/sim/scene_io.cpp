#include <stdexcept>

#include "sim/scene.hpp"

namespace sg::sim {

const char* to_string(Shape s) {
  return s == Shape::box ? "box" : "cylinder";
}

namespace {
cv::Mat to_mat(const cv::Affine3d& a) {
  return cv::Mat(a.matrix, true);
}

cv::Affine3d read_pose(const cv::FileNode& n, const std::string& path, const char* key) {
  cv::Mat m;
  n[key] >> m;
  if (m.rows != 4 || m.cols != 4)
    throw std::runtime_error("ground truth " + path + ": key '" + key + "' is not a 4x4 matrix");
  m.convertTo(m, CV_64F);
  return cv::Affine3d(cv::Matx44d(m));
}
}  // namespace

void save_ground_truth(const std::string& path, const SimScene& s,
                       const calib::StereoCalibration& truth) {
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::WRITE);
  } catch (const cv::Exception&) {
  }
  if (!fs.isOpened()) throw std::runtime_error("ground truth " + path + ": cannot write");
  calib::write_stereo_calibration(fs, truth);
  fs << "seed" << static_cast<double>(s.seed);
  fs << "T_cam_table" << to_mat(s.T_cam_table);
  fs << "table_size" << cv::Mat(cv::Vec2d(s.table_size));
  fs << "table_texture" << s.table_texture;
  fs << "light_direction" << cv::Mat(s.light.direction);
  fs << "light_ambient" << s.light.ambient << "light_diffuse" << s.light.diffuse;
  fs << "gain_left" << s.light.gain_left << "gain_right" << s.light.gain_right;
  fs << "light_shadows" << static_cast<int>(s.light.shadows) << "light_specular" << s.light.specular
     << "light_shininess" << s.light.shininess;
  fs << "noise_sigma" << s.noise_sigma << "blur_sigma" << s.blur_sigma;
  fs << "objects"
     << "[";
  for (const auto& o : s.objects) {
    fs << "{"
       << "name" << o.name << "shape" << to_string(o.shape) << "size" << cv::Mat(o.size)
       << "T_cam_obj" << to_mat(o.T_cam_obj) << "texture" << o.texture << "texel_m" << o.texel_m
       << "workpiece" << static_cast<int>(o.workpiece) << "}";
  }
  fs << "]";
}

SimScene load_ground_truth(const std::string& path) {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ))
      throw std::runtime_error("ground truth " + path + ": cannot open");
  } catch (const cv::Exception&) {
    throw std::runtime_error("ground truth " + path + ": cannot parse");
  }
  SimScene s;
  if (fs["objects"].empty() || fs["T_cam_table"].empty())
    throw std::runtime_error("ground truth " + path + ": missing 'objects' or 'T_cam_table'");
  s.seed = static_cast<uint64_t>(static_cast<double>(fs["seed"]));
  s.T_cam_table = read_pose(fs.root(), path, "T_cam_table");
  cv::Mat ts;
  fs["table_size"] >> ts;
  if (ts.total() == 2) s.table_size = {ts.at<double>(0), ts.at<double>(1)};
  fs["table_texture"] >> s.table_texture;
  cv::Mat ld;
  fs["light_direction"] >> ld;
  if (ld.total() == 3) s.light.direction = {ld.at<double>(0), ld.at<double>(1), ld.at<double>(2)};
  s.light.ambient = fs["light_ambient"];
  s.light.diffuse = fs["light_diffuse"];
  s.light.gain_left = fs["gain_left"];
  s.light.gain_right = fs["gain_right"];
  // Absent in files written before shadows and highlights: none.
  if (!fs["light_shadows"].empty()) s.light.shadows = static_cast<int>(fs["light_shadows"]) != 0;
  if (!fs["light_specular"].empty()) s.light.specular = fs["light_specular"];
  if (!fs["light_shininess"].empty()) s.light.shininess = fs["light_shininess"];
  s.noise_sigma = fs["noise_sigma"];
  s.blur_sigma = fs["blur_sigma"];
  for (const auto& n : fs["objects"]) {
    SimObject o;
    n["name"] >> o.name;
    std::string shape;
    n["shape"] >> shape;
    o.shape = shape == "cylinder" ? Shape::cylinder : Shape::box;
    cv::Mat sz;
    n["size"] >> sz;
    if (sz.total() != 3) throw std::runtime_error("ground truth " + path + ": bad object size");
    o.size = {sz.at<double>(0), sz.at<double>(1), sz.at<double>(2)};
    o.T_cam_obj = read_pose(n, path, "T_cam_obj");
    n["texture"] >> o.texture;
    o.texel_m = n["texel_m"];
    o.workpiece = static_cast<int>(n["workpiece"]) != 0;
    s.objects.push_back(o);
  }
  return s;
}

}  // namespace sg::sim
