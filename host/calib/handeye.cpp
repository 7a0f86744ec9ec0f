#include "calib/handeye.hpp"
#include "geometry/rotation.hpp"

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <stdexcept>

namespace sg::calib {
namespace {

double angle_deg(const cv::Matx33d& R) {
  return geometry::rotation_angle(R) * 180.0 / CV_PI;
}

bool proper_rotation(const cv::Mat& R) {
  return cv::checkRange(R) && std::abs(cv::determinant(R) - 1.0) < 1e-3 &&
         cv::norm(R * R.t(), cv::Mat::eye(3, 3, CV_64F)) < 1e-3;
}

// The rotation nearest to M (Frobenius norm).
cv::Matx33d nearest_rotation(const cv::Mat& M) {
  cv::Mat w, u, vt;
  cv::SVD::compute(M, w, u, vt);
  cv::Mat R = u * vt;
  if (cv::determinant(R) < 0) {
    u.col(2) *= -1;
    R = u * vt;
  }
  return cv::Matx33d(R);
}

// Mean of poses: translations averaged, rotations averaged and projected back onto SO(3).
cv::Affine3d mean_pose(const std::vector<cv::Affine3d>& v) {
  cv::Matx33d Rs = cv::Matx33d::zeros();
  cv::Vec3d ts(0, 0, 0);
  for (const auto& a : v) {
    Rs += a.rotation();
    ts += a.translation();
  }
  return cv::Affine3d(nearest_rotation(cv::Mat(Rs)), ts * (1.0 / static_cast<double>(v.size())));
}

void residuals(HandEyeSolution& s, const std::vector<cv::Affine3d>& T_bg,
               const std::vector<cv::Affine3d>& T_cb) {
  double se = 0, sa = 0;
  const cv::Affine3d T_cam_base = s.T_base_cam.inv();
  for (size_t i = 0; i < T_bg.size(); ++i) {
    const cv::Affine3d pred = T_cam_base * T_bg[i] * s.T_gripper_board;
    const double e = cv::norm(pred.translation() - T_cb[i].translation()) * 1000.0;
    const double a = angle_deg(pred.rotation() * T_cb[i].rotation().t());
    se += e * e;
    sa += a * a;
    s.max_mm = std::max(s.max_mm, e);
    s.max_deg = std::max(s.max_deg, a);
  }
  s.rms_mm = std::sqrt(se / static_cast<double>(T_bg.size()));
  s.rms_deg = std::sqrt(sa / static_cast<double>(T_bg.size()));
}

// A solver's rotation projected onto SO(3): the hand-eye file reads nothing less orthonormal than
// 1e-6, and what `handeye` writes `locate` must read.
cv::Affine3d affine(const cv::Mat& R, const cv::Mat& t) {
  return cv::Affine3d(nearest_rotation(R), cv::Vec3d(t.reshape(1, 3)));
}

// Affine3d::inv() inverts the 4x4 matrix as a whole, which leaves 1e-17s in its last row; the
// hand-eye file wants 0 0 0 1 there.
cv::Affine3d rigid_inverse(const cv::Affine3d& T) {
  const cv::Matx33d Rt = T.rotation().t();
  return cv::Affine3d(Rt, -(Rt * T.translation()));
}

}  // namespace

HandEyeResult solve_eye_to_hand(const std::vector<cv::Affine3d>& T_bg,
                                const std::vector<cv::Affine3d>& T_cb) {
  if (T_bg.size() != T_cb.size())
    throw std::invalid_argument("hand-eye: " + std::to_string(T_bg.size()) + " arm poses but " +
                                std::to_string(T_cb.size()) + " board poses");
  if (T_bg.size() < 3) throw std::invalid_argument("hand-eye: need at least 3 views");
  // Eye-to-hand through the eye-in-hand solvers: feed base-from-gripper inverted (gripper <- base).
  std::vector<cv::Mat> R_gb, t_gb, R_cb, t_cb, R_bc, t_bc;  // R_bc: board <- cam
  for (size_t i = 0; i < T_bg.size(); ++i) {
    const cv::Affine3d gb = T_bg[i].inv(), bc = T_cb[i].inv();
    R_gb.push_back(cv::Mat(gb.rotation()));
    t_gb.push_back(cv::Mat(gb.translation()));
    R_cb.push_back(cv::Mat(T_cb[i].rotation()));
    t_cb.push_back(cv::Mat(T_cb[i].translation()));
    R_bc.push_back(cv::Mat(bc.rotation()));
    t_bc.push_back(cv::Mat(bc.translation()));
  }
  HandEyeResult res;
  const std::pair<const char*, cv::HandEyeCalibrationMethod> he[] = {
      {"tsai", cv::CALIB_HAND_EYE_TSAI},
      {"park", cv::CALIB_HAND_EYE_PARK},
      {"horaud", cv::CALIB_HAND_EYE_HORAUD},
      {"andreff", cv::CALIB_HAND_EYE_ANDREFF},
      {"daniilidis", cv::CALIB_HAND_EYE_DANIILIDIS}};
  for (const auto& [name, method] : he) {
    HandEyeSolution s;
    s.method = name;
    try {
      cv::Mat R, t;
      cv::calibrateHandEye(R_gb, t_gb, R_cb, t_cb, R, t, method);
      if (proper_rotation(R) && cv::checkRange(t)) {
        s.T_base_cam = affine(R, t);  // "cam2gripper" of the inverted problem = base <- cam
        std::vector<cv::Affine3d> mounts;
        for (size_t i = 0; i < T_bg.size(); ++i)
          mounts.push_back(T_bg[i].inv() * s.T_base_cam * T_cb[i]);
        s.T_gripper_board = mean_pose(mounts);
        s.ok = true;
      }
    } catch (const cv::Exception&) {
    }
    res.solutions.push_back(s);
  }
  // Robot-world-hand-eye: T_board_cam * T_cam_base = T_board_gripper * T_gripper_base.
  const std::pair<const char*, cv::RobotWorldHandEyeCalibrationMethod> rw[] = {
      {"shah", cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH}, {"li", cv::CALIB_ROBOT_WORLD_HAND_EYE_LI}};
  for (const auto& [name, method] : rw) {
    HandEyeSolution s;
    s.method = name;
    try {
      cv::Mat R_wb, t_wb, R_cg, t_cg;  // cam <- base, board <- gripper
      cv::calibrateRobotWorldHandEye(R_bc, t_bc, R_gb, t_gb, R_wb, t_wb, R_cg, t_cg, method);
      if (proper_rotation(R_wb) && proper_rotation(R_cg)) {
        s.T_base_cam = rigid_inverse(affine(R_wb, t_wb));
        s.T_gripper_board = rigid_inverse(affine(R_cg, t_cg));
        s.ok = true;
      }
    } catch (const cv::Exception&) {
    }
    res.solutions.push_back(s);
  }
  double best = 1e300;
  for (size_t i = 0; i < res.solutions.size(); ++i) {
    auto& s = res.solutions[i];
    if (!s.ok) continue;
    residuals(s, T_bg, T_cb);
    const double score = s.rms_mm + s.rms_deg;  // 1 mm weighs as 1 degree
    if (score < best) {
      best = score;
      res.best = static_cast<int>(i);
    }
  }
  if (res.best < 0) throw std::runtime_error("hand-eye: no solver found a solution");
  return res;
}

bool board_pose(const cv::Mat& image, const Board& board, const cv::Mat& K, const cv::Mat& D,
                cv::Affine3d& T) {
  const Detection d = detect_board(image, board);
  if (!d.found) return false;
  std::vector<cv::Point3f> obj;
  for (int id : d.ids) obj.push_back(board.corner(id));
  cv::Mat rv, tv;
  if (!cv::solvePnP(obj, d.corners, K, D, rv, tv, false, cv::SOLVEPNP_ITERATIVE)) return false;
  cv::Mat R;
  cv::Rodrigues(rv, R);
  T = affine(R, tv);
  return true;
}

std::vector<cv::Affine3d> board_poses(const std::vector<cv::Mat>& images, const Board& board,
                                      const cv::Mat& K, const cv::Mat& D,
                                      const std::vector<std::string>& names) {
  std::vector<cv::Affine3d> out;
  for (size_t i = 0; i < images.size(); ++i) {
    cv::Affine3d T;
    if (!board_pose(images[i], board, K, D, T))
      throw std::invalid_argument("board (" + board.describe() + ") not found in " +
                                  (i < names.size() ? names[i] : "view " + std::to_string(i)));
    out.push_back(T);
  }
  return out;
}

std::vector<cv::Affine3d> load_poses(const std::string& path, const std::string& key) {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ))
      throw std::runtime_error("poses " + path + ": cannot open");
  } catch (const cv::Exception&) {
    throw std::runtime_error("poses " + path + ": cannot parse");
  }
  const cv::FileNode n = fs[key];
  if (n.empty() || !n.isSeq())
    throw std::runtime_error("poses " + path + ": missing list '" + key + "'");
  std::vector<cv::Affine3d> out;
  int i = 0;
  for (const auto& e : n) {
    cv::Mat m;
    e >> m;
    if (m.rows != 4 || m.cols != 4 || !cv::checkRange(m))
      throw std::runtime_error("poses " + path + ": entry " + std::to_string(i) + " of '" + key +
                               "' is not a finite 4x4 matrix");
    m.convertTo(m, CV_64F);
    if (!proper_rotation(m(cv::Rect(0, 0, 3, 3))))
      throw std::runtime_error("poses " + path + ": entry " + std::to_string(i) +
                               " has no proper rotation");
    out.emplace_back(cv::Matx44d(m));
    ++i;
  }
  return out;
}

void save_poses(const std::string& path, const std::vector<cv::Affine3d>& poses,
                const std::string& key) {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) throw std::runtime_error("poses " + path + ": cannot write");
  fs << key << "[";
  for (const auto& p : poses) fs << cv::Mat(p.matrix, true);
  fs << "]";
}

HandEyeFile hand_eye_file(const HandEyeResult& r) {
  const HandEyeSolution& b = r.chosen();
  HandEyeFile f;
  f.T_base_cam = b.T_base_cam;
  f.T_gripper_board = b.T_gripper_board;
  f.method = b.method;
  f.rms_mm = b.rms_mm;
  f.rms_deg = b.rms_deg;
  for (const auto& s : r.solutions) f.methods.push_back({s.method, s.ok, s.rms_mm, s.rms_deg});
  return f;
}

}  // namespace sg::calib
