#include "target/hand_eye.hpp"

#include <cmath>
#include <stdexcept>

namespace sg::target {

HandEye load_hand_eye(const std::string& path) {
  auto fail = [&](const std::string& what) -> std::runtime_error {
    return std::runtime_error("hand-eye file " + path + ": " + what);
  };
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) throw fail("cannot open (missing or unreadable)");
  } catch (const cv::Exception&) {
    throw fail("not a readable YAML/XML file");
  }
  HandEye he;
  try {
    cv::Mat T;
    fs["T_base_cam"] >> T;
    if (T.empty()) throw fail("missing key 'T_base_cam'");
    if (T.rows != 4 || T.cols != 4) throw fail("'T_base_cam' must be a 4x4 matrix");
    T.convertTo(T, CV_64F);
    const cv::Matx44d M(T);
    const cv::Matx33d R = cv::Matx33d(M(0, 0), M(0, 1), M(0, 2), M(1, 0), M(1, 1), M(1, 2), M(2, 0),
                                      M(2, 1), M(2, 2));
    const cv::Matx33d E = R.t() * R - cv::Matx33d::eye();
    double err = 0;
    for (int i = 0; i < 9; ++i) err = std::max(err, std::abs(E.val[i]));
    if (err > 1e-6 || cv::determinant(R) < 0 || M(3, 0) != 0 || M(3, 1) != 0 || M(3, 2) != 0 ||
        M(3, 3) != 1)
      throw fail("'T_base_cam' is not a rigid motion (rotation not orthonormal or bad last row)");
    he.T_base_cam = cv::Affine3d(M);
    if (!fs["rms_position"].empty()) he.rms_position = static_cast<double>(fs["rms_position"]);
    if (!fs["method"].empty()) he.method = static_cast<std::string>(fs["method"]);
  } catch (const cv::Exception& e) {
    throw fail(std::string("malformed content (") + e.err + ")");
  }
  return he;
}

void save_hand_eye(const std::string& path, const HandEye& he) {
  cv::FileStorage fs;
  if (!fs.open(path, cv::FileStorage::WRITE))
    throw std::runtime_error("hand-eye file " + path + ": cannot open for writing");
  fs << "T_base_cam" << cv::Mat(he.T_base_cam.matrix, true);
  fs << "rms_position" << he.rms_position << "method" << he.method;
}

}  // namespace sg::target
