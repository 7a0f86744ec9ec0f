// Stage 8c of locate: the support plane's tilt as a measurement of a far face's own
// (locate_stages.hpp). The pose's covariance is of the perturbation (w, v) with R' = Exp(w) R,
// t' = Exp(w) t + v (pose.cpp); the plane's normal measures w's two components across the face's
// normal, and nothing of its yaw or position but what their covariance with the tilt carries.
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/calib3d.hpp>

#include "locate/locate_stages.hpp"

namespace sg::locate {
namespace {

std::string fixed(double v, int digits) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

}  // namespace

TablePriorCheck apply_table_prior(const WorkpieceModel& model, const SupportPlane& plane,
                                  const TablePriorOptions& o, cv::Affine3d& T_rect_obj,
                                  cv::Matx66d& covariance) {
  TablePriorCheck out;
  const cv::Matx33d R = T_rect_obj.rotation();
  const cv::Vec3d n_face(R(0, 2), R(1, 2), R(2, 2));  // the face's outward normal
  const cv::Vec3d up = -plane.normal;                 // the table's, towards the camera
  out.tilt_deg = std::acos(std::clamp(n_face.dot(up), -1.0, 1.0)) * 180 / CV_PI;
  // The chi-square below sees the tilt's sine: a face turned over (its normal near -up, a
  // mirrored pose) would pass it. No part lying on the table is seen tilted this far from it.
  if (out.tilt_deg > o.max_tilt_deg) {
    out.why = "face tilted " + fixed(out.tilt_deg, 1) + " deg from the table (limit " +
              fixed(o.max_tilt_deg, 1) + ")";
    return out;
  }

  Eigen::Matrix<double, 6, 6> C;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) C(i, j) = covariance(i, j);

  // Height: the face's centre above the plane, against the model's thickness. Its variance: the
  // centre's (perturbation Jacobian (-[c]x | I)) along the normal, plus the plane's.
  const cv::Vec3d c = T_rect_obj * cv::Vec3d(0, 0, 0.5 * model.thickness);
  out.height_m = plane.height(c) - model.thickness;
  Eigen::Matrix<double, 1, 6> Jh;
  const Eigen::Vector3d nE(plane.normal[0], plane.normal[1], plane.normal[2]);
  const Eigen::Vector3d cE(c[0], c[1], c[2]);
  // d(n . c) / dw = n . (w x c) = w . (c x n), d(n . c) / dv = n (the height is minus that).
  Jh.leftCols<3>() = cE.cross(nE).transpose();
  Jh.rightCols<3>() = nE.transpose();
  const double var_h = (Jh * C * Jh.transpose())(0) + plane.height_variance(c);
  out.height_sigma_m = std::sqrt(std::max(0.0, var_h));
  if (std::abs(out.height_m) > o.max_height_sigmas * out.height_sigma_m + o.height_tolerance_m) {
    out.why = "face " + fixed(out.height_m * 1e3, 1) + " mm off the table's height (sigma " +
              fixed(out.height_sigma_m * 1e3, 1) + " mm)";
    return out;
  }

  // Tilt: in a basis (u1, u2) across the face's normal, the table's normal's components z are
  // what w must turn the face's normal by (w x n_face); d(u_i . (w x n)) / dw = (n x u_i).
  cv::Vec3d u1 = std::abs(n_face[0]) < 0.9 ? cv::Vec3d(1, 0, 0) : cv::Vec3d(0, 1, 0);
  u1 = u1 - u1.dot(n_face) * n_face;
  u1 /= cv::norm(u1);
  const cv::Vec3d u2 = n_face.cross(u1);
  Eigen::Matrix<double, 2, 6> H = Eigen::Matrix<double, 2, 6>::Zero();
  Eigen::Vector2d z;
  Eigen::Matrix<double, 2, 3> U;
  const cv::Vec3d us[2] = {u1, u2};
  for (int i = 0; i < 2; ++i) {
    const cv::Vec3d row = n_face.cross(us[i]);
    for (int k = 0; k < 3; ++k) {
      H(i, k) = row[k];
      U(i, k) = us[i][k];
    }
    z[i] = us[i].dot(up);
  }
  Eigen::Matrix3d Cn;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Cn(i, j) = plane.covariance(i, j);
  const double lean = o.lean_sigma_deg * CV_PI / 180;
  const Eigen::Matrix2d Rm = U * Cn * U.transpose() + lean * lean * Eigen::Matrix2d::Identity();
  const Eigen::Matrix2d S = H * C * H.transpose() + Rm;
  const Eigen::LDLT<Eigen::Matrix2d> Sf(S);
  if (Sf.info() != Eigen::Success || !(S.determinant() > 0)) {
    out.why = "singular tilt covariance";
    return out;
  }
  out.chi2 = z.dot(Sf.solve(z));
  if (!(out.chi2 <= o.max_chi2)) {
    out.why = "face tilted " + fixed(out.tilt_deg, 2) + " deg from the table (chi2 " +
              fixed(out.chi2, 1) + ", limit " + fixed(o.max_chi2, 1) + ")";
    return out;
  }
  // The Kalman update: K = C H^T S^-1, d = K z, C' = (I - K H) C (Joseph form, symmetric).
  const Eigen::Matrix<double, 6, 2> K = (Sf.solve(H * C)).transpose();
  const Eigen::Matrix<double, 6, 1> d = K * z;
  const Eigen::Matrix<double, 6, 6> I_KH = Eigen::Matrix<double, 6, 6>::Identity() - K * H;
  const Eigen::Matrix<double, 6, 6> Cu = I_KH * C * I_KH.transpose() + K * Rm * K.transpose();
  // Applied about the face's centre: the perturbation's rotation about the rectified origin
  // would swing the centre by |w|^2 |c| / 2 at second order (1 mm for 2.5 deg at 1 m).
  const cv::Vec3d dw(d[0], d[1], d[2]);
  cv::Matx33d dR;
  cv::Rodrigues(dw, dR);
  const cv::Vec3d c_new = c + dw.cross(c) + cv::Vec3d(d[3], d[4], d[5]);
  const cv::Matx33d R_new = dR * R;
  T_rect_obj = cv::Affine3d(R_new, c_new - R_new * cv::Vec3d(0, 0, 0.5 * model.thickness));
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) covariance(i, j) = 0.5 * (Cu(i, j) + Cu(j, i));
  out.applied = true;
  return out;
}

}  // namespace sg::locate
