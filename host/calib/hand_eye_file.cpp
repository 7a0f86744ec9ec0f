#include "calib/hand_eye_file.hpp"

#include <cmath>
#include <stdexcept>

namespace sg::calib {
namespace {

struct Reader {
  const std::string& path;
  std::runtime_error fail(const std::string& key, const std::string& what) const {
    return std::runtime_error("hand-eye file " + path + ": " + key + ": " + what);
  }

  cv::Affine3d rigid(const cv::FileNode& n, const std::string& key) const {
    cv::Mat T;
    n >> T;
    if (T.empty()) throw fail(key, "missing (a 4x4 matrix)");
    if (T.rows != 4 || T.cols != 4) throw fail(key, "must be a 4x4 matrix");
    T.convertTo(T, CV_64F);
    if (!cv::checkRange(T)) throw fail(key, "not finite");
    const cv::Matx44d M(T);
    const cv::Matx33d R(M(0, 0), M(0, 1), M(0, 2), M(1, 0), M(1, 1), M(1, 2), M(2, 0), M(2, 1),
                        M(2, 2));
    const cv::Matx33d E = R.t() * R - cv::Matx33d::eye();
    double err = 0;
    for (int i = 0; i < 9; ++i) err = std::max(err, std::abs(E.val[i]));
    if (err > 1e-6 || cv::determinant(R) < 0 || M(3, 0) != 0 || M(3, 1) != 0 || M(3, 2) != 0 ||
        M(3, 3) != 1)
      throw fail(key, "not a rigid motion (rotation not orthonormal or bad last row)");
    return cv::Affine3d(M);
  }

  double residual(const cv::FileNode& n, const std::string& key) const {
    if (!n.isReal() && !n.isInt()) throw fail(key, "not a number");
    const double v = static_cast<double>(n);
    if (!(v >= 0) || !std::isfinite(v)) throw fail(key, "must be a finite number >= 0");
    return v;
  }

  std::string text(const cv::FileNode& n, const std::string& key) const {
    if (!n.isString()) throw fail(key, "not a string");
    return static_cast<std::string>(n);
  }
};

}  // namespace

HandEyeFile load_hand_eye(const std::string& path) {
  const Reader rd{path};
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ))
      throw rd.fail("file", "cannot open (missing or unreadable)");
  } catch (const cv::Exception&) {
    throw rd.fail("file", "not a readable YAML/XML file");
  }
  HandEyeFile he;
  try {
    he.T_base_cam = rd.rigid(fs["T_base_cam"], "T_base_cam");
    if (!fs["T_gripper_board"].empty())
      he.T_gripper_board = rd.rigid(fs["T_gripper_board"], "T_gripper_board");
    if (!fs["method"].empty()) he.method = rd.text(fs["method"], "method");
    if (!fs["rms_mm"].empty()) he.rms_mm = rd.residual(fs["rms_mm"], "rms_mm");
    if (!fs["rms_deg"].empty()) he.rms_deg = rd.residual(fs["rms_deg"], "rms_deg");
    if (fs["rms_mm"].empty() && !fs["rms_position"].empty())
      he.rms_mm = 1000.0 * rd.residual(fs["rms_position"], "rms_position");
    const cv::FileNode ms = fs["methods"];
    if (!ms.empty()) {
      if (!ms.isSeq()) throw rd.fail("methods", "not a list");
      int i = 0;
      for (const auto& m : ms) {
        const std::string k = "methods[" + std::to_string(i++) + "].";
        HandEyeMethodResidual r;
        r.method = rd.text(m["method"], k + "method");
        if (!m["ok"].isInt()) throw rd.fail(k + "ok", "not 0 or 1");
        r.ok = static_cast<int>(m["ok"]) != 0;
        r.rms_mm = rd.residual(m["rms_mm"], k + "rms_mm");
        r.rms_deg = rd.residual(m["rms_deg"], k + "rms_deg");
        he.methods.push_back(r);
      }
    }
  } catch (const cv::Exception& e) {
    throw rd.fail("file", std::string("malformed content (") + e.err + ")");
  }
  return he;
}

void save_hand_eye(const std::string& path, const HandEyeFile& he) {
  cv::FileStorage fs;
  if (!fs.open(path, cv::FileStorage::WRITE))
    throw std::runtime_error("hand-eye file " + path + ": cannot open for writing");
  fs << "T_base_cam" << cv::Mat(he.T_base_cam.matrix, true);
  if (he.T_gripper_board) fs << "T_gripper_board" << cv::Mat(he.T_gripper_board->matrix, true);
  fs << "method" << he.method << "rms_mm" << he.rms_mm << "rms_deg" << he.rms_deg;
  if (!he.methods.empty()) {
    fs << "methods"
       << "[";
    for (const auto& s : he.methods)
      fs << "{"
         << "method" << s.method << "ok" << static_cast<int>(s.ok) << "rms_mm" << s.rms_mm
         << "rms_deg" << s.rms_deg << "}";
    fs << "]";
  }
}

}  // namespace sg::calib
