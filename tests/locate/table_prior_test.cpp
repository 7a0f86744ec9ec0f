// The table's tilt as a measurement of a far face's own (apply_table_prior, locate stage 8c). A
// face 1 m away lying on a table seen 50 deg off its normal; its pose's covariance is that of a
// far face (tilt 3 deg, yaw 0.3 deg, the centre pinned to 1 mm, so the perturbation's
// translation carries the rotation about the rectified origin). Checked: a face that lies on the
// table takes the table's tilt and keeps its centre and yaw, with the rotation's sigma down to
// the plane's and the lean's; one tilted beyond its own sigma, turned over, or raised off the
// table, or sunk into it, keeps its pose and says why.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <cmath>

#include "locate/locate_stages.hpp"

namespace {

using sg::locate::SupportPlane;
using sg::locate::TablePriorOptions;

constexpr double kDeg = CV_PI / 180;
constexpr double kThickness = 0.03;

cv::Matx33d rodrigues(const cv::Vec3d& w) {
  cv::Matx33d R;
  cv::Rodrigues(w, R);
  return R;
}

// The table: its normal (away from the camera) tilted 50 deg about the camera's x axis, 1.0 m
// along it; the normal to 0.05 deg, the distance to 0.5 mm.
SupportPlane table() {
  SupportPlane p;
  p.normal = rodrigues({-50 * kDeg, 0, 0}) * cv::Vec3d(0, 0, 1);
  p.distance = 1.0;
  const double sn = 0.05 * kDeg;
  for (int i = 0; i < 3; ++i) p.covariance(i, i) = sn * sn;
  p.covariance(3, 3) = 0.0005 * 0.0005;
  return p;
}

// A part lying on it: its face's normal the table's up, turned by `yaw` about it, its face's
// centre at `at` on the plane raised by the thickness (+ `raise`), then tilted by `tilt` about
// its own x axis through the face's centre.
cv::Affine3d part(const SupportPlane& p, const cv::Vec3d& at, double yaw, double tilt,
                  double raise = 0) {
  const cv::Vec3d up = -p.normal;
  cv::Vec3d x = cv::Vec3d(1, 0, 0) - up[0] * up;
  x /= cv::norm(x);
  const cv::Vec3d y = up.cross(x);
  const cv::Matx33d B(x[0], y[0], up[0], x[1], y[1], up[1], x[2], y[2], up[2]);
  const cv::Matx33d R = B * rodrigues({0, 0, yaw}) * rodrigues({tilt, 0, 0});
  // The plane's point under `at` (along the normal), raised to the face's height.
  const cv::Vec3d foot = at + (p.distance - p.normal.dot(at)) * p.normal;
  const cv::Vec3d face = foot + (kThickness + raise) * up;
  return cv::Affine3d(R, face - R * cv::Vec3d(0, 0, kThickness / 2));
}

// A far face's covariance: rotation sigmas 3, 3 deg across its normal and 0.3 deg about it; the
// face centre c to 1 mm, so v = -w x c + e (e 1 mm) in the (w, v) perturbation.
cv::Matx66d far_covariance(const cv::Affine3d& T) {
  const cv::Matx33d R = T.rotation();
  const cv::Matx33d Dr =
      cv::Matx33d::diag({std::pow(3 * kDeg, 2), std::pow(3 * kDeg, 2), std::pow(0.3 * kDeg, 2)});
  const cv::Matx33d Cw = R * Dr * R.t();
  const cv::Vec3d c = T * cv::Vec3d(0, 0, kThickness / 2);
  const cv::Matx33d Kc(0, -c[2], c[1], c[2], 0, -c[0], -c[1], c[0], 0);  // [c]x: -w x c = [c]x w
  const cv::Matx33d Cvv = Kc * Cw * Kc.t() + cv::Matx33d::eye() * 1e-6;
  const cv::Matx33d Cvw = Kc * Cw;
  cv::Matx66d C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      C(i, j) = Cw(i, j);
      C(i + 3, j + 3) = Cvv(i, j);
      C(i + 3, j) = Cvw(i, j);
      C(i, j + 3) = Cvw(j, i);
    }
  return C;
}

sg::locate::WorkpieceModel model() {
  sg::locate::WorkpieceModel m;
  m.face_width = 0.05;
  m.face_height = 0.04;
  m.thickness = kThickness;
  return m;
}

double angle_deg(const cv::Matx33d& A, const cv::Matx33d& B) {
  cv::Vec3d w;
  cv::Rodrigues(A.t() * B, w);
  return cv::norm(w) / kDeg;
}

cv::Vec3d normal_of(const cv::Affine3d& T) {
  const cv::Matx33d R = T.rotation();
  return {R(0, 2), R(1, 2), R(2, 2)};
}

TEST(TablePrior, AFarFaceOnTheTableTakesItsTiltAndKeepsItsCentreAndYaw) {
  const SupportPlane p = table();
  const TablePriorOptions o;
  const cv::Affine3d truth = part(p, {0.05, 0.02, 1.0}, 0.7, 0);
  // The estimate: 2.5 deg off in tilt, turned about the face's centre (so its centre is right),
  // its yaw right.
  const cv::Vec3d c = truth * cv::Vec3d(0, 0, kThickness / 2);
  const cv::Matx33d dR = rodrigues(truth.rotation() * cv::Vec3d(2.5 * kDeg, 0, 0));
  cv::Affine3d T(dR * truth.rotation(),
                 c - dR * truth.rotation() * cv::Vec3d(0, 0, kThickness / 2));
  cv::Matx66d C = far_covariance(T);
  const sg::locate::TablePriorCheck r = sg::locate::apply_table_prior(model(), p, o, T, C);
  ASSERT_TRUE(r.applied) << r.why;
  EXPECT_NEAR(r.tilt_deg, 2.5, 0.01);
  EXPECT_NEAR(r.height_m, 0, 0.0005);  // tilted about its centre: its height is the part's
  // The tilt goes nearly all the way to the table's (its own sigma 3 deg against the table's
  // 0.3): within 0.1 deg of the truth, and the rotation as a whole too (the yaw kept).
  EXPECT_LT(std::acos(std::min(1.0, normal_of(T).dot(-p.normal))) / kDeg, 0.1);
  EXPECT_LT(angle_deg(T.rotation(), truth.rotation()), 0.1);
  // The centre stays where the images put it.
  EXPECT_LT(cv::norm(T * cv::Vec3d(0, 0, kThickness / 2) - c), 0.0002);
  // The rotation's sigma: across the normal the face's own 3 deg fused with the lean's and the
  // plane's (0.05 deg), about it the yaw's own 0.3 deg.
  const double sr = std::sqrt(cv::trace(C.get_minor<3, 3>(0, 0))) / kDeg;
  const double table_var = o.lean_sigma_deg * o.lean_sigma_deg + 0.05 * 0.05;
  const double fused_var = 1 / (1 / 9.0 + 1 / table_var);
  EXPECT_NEAR(sr, std::sqrt(2 * fused_var + 0.3 * 0.3), 0.01);
}

TEST(TablePrior, AFaceTiltedBeyondItsOwnSigmaKeepsItsPose) {
  const SupportPlane p = table();
  const TablePriorOptions o;
  // Leaning 12 deg on something (about its centre) with its tilt known to 3 deg: chi2 about 16.
  cv::Affine3d T = part(p, {0.0, 0.0, 1.0}, 0.2, 12 * kDeg);
  cv::Matx66d C = far_covariance(T);
  const cv::Affine3d before = T;
  const cv::Matx66d C0 = C;
  const sg::locate::TablePriorCheck r = sg::locate::apply_table_prior(model(), p, o, T, C);
  EXPECT_FALSE(r.applied);
  EXPECT_GT(r.chi2, o.max_chi2);
  EXPECT_NE(r.why.find("tilted"), std::string::npos) << r.why;
  EXPECT_EQ(cv::norm(T.matrix - before.matrix), 0);
  EXPECT_EQ(cv::norm(C - C0), 0);
}

TEST(TablePrior, AFaceTurnedOverIsNotLyingOnTheTable) {
  const SupportPlane p = table();
  const TablePriorOptions o;
  // Its normal 175 deg from the table's (a mirrored pose): the tilt's sine alone is small.
  cv::Affine3d T = part(p, {0.0, 0.0, 1.0}, 0.2, 175 * kDeg);
  cv::Matx66d C = far_covariance(T);
  const sg::locate::TablePriorCheck r = sg::locate::apply_table_prior(model(), p, o, T, C);
  EXPECT_FALSE(r.applied);
  EXPECT_NEAR(r.tilt_deg, 175, 0.01);
  EXPECT_NE(r.why.find("tilted"), std::string::npos) << r.why;
}

TEST(TablePrior, AFaceOffTheTablesHeightKeepsItsPose) {
  const SupportPlane p = table();
  const TablePriorOptions o;
  for (const double raise : {0.012, -0.008}) {  // on a 12 mm shim; sunk 8 mm (a thinner part)
    cv::Affine3d T = part(p, {0.0, 0.0, 1.0}, 0.2, 0, raise);
    cv::Matx66d C = far_covariance(T);
    const sg::locate::TablePriorCheck r = sg::locate::apply_table_prior(model(), p, o, T, C);
    EXPECT_FALSE(r.applied) << raise;
    EXPECT_NEAR(r.height_m, raise, 1e-6);
    EXPECT_NE(r.why.find("height"), std::string::npos) << r.why;
  }
  // Within the tolerance and its sigma (1 mm and the plane's 0.5 mm, x 3, + 2 mm): taken.
  cv::Affine3d T = part(p, {0.0, 0.0, 1.0}, 0.2, 0, 0.004);
  cv::Matx66d C = far_covariance(T);
  EXPECT_TRUE(sg::locate::apply_table_prior(model(), p, o, T, C).applied);
}

}  // namespace
