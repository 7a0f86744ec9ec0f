// Stage 6 of locate: the 6-D pose of a recognised face from its stereo points.
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <optional>

#include "locate/locate_stages.hpp"

namespace sg::locate {
namespace {

cv::Vec3d triangulate(const stereo::RectifiedRig& c, cv::Point2f l, double xr) {
  return c.triangulate_rectified(l.x, l.y, l.x - xr);
}

// The point where the ray through pixel p meets the plane n.X = n.c.
cv::Vec3d on_plane(const stereo::RectifiedRig& c, cv::Point2d p, const cv::Vec3d& n,
                   const cv::Vec3d& c0) {
  const cv::Vec3d ray = c.ray(p);
  return ray * (n.dot(c0) / n.dot(ray));
}

struct Obs {
  cv::Vec3d Q;           // model point (object frame)
  cv::Point2d left;      // observed rectified left pixel
  double disparity = 0;  // observed disparity, < 0 when there is none
  double sigma_d = 0;
};

// Residuals (left u, v in px / sigma_px; disparity / sigma_d) of pose (R, t).
void residuals(const std::vector<Obs>& obs, const stereo::RectifiedRig& c, const cv::Matx33d& R,
               const cv::Vec3d& t, double sigma_px, Eigen::VectorXd& r) {
  int k = 0;
  for (const auto& o : obs) {
    const cv::Vec3d X = R * o.Q + t;
    const cv::Point2d p = c.project(X);
    r[k++] = (p.x - o.left.x) / sigma_px;
    r[k++] = (p.y - o.left.y) / sigma_px;
    if (o.disparity > 0) r[k++] = (c.disparity(X[2]) - o.disparity) / o.sigma_d;
  }
}

void perturb(const cv::Matx33d& R, const cv::Vec3d& t, const Eigen::Matrix<double, 6, 1>& d,
             cv::Matx33d& R2, cv::Vec3d& t2) {
  cv::Matx33d dR;
  cv::Rodrigues(cv::Vec3d(d[0], d[1], d[2]), dR);
  R2 = dR * R;
  t2 = dR * t + cv::Vec3d(d[3], d[4], d[5]);
}

// Gauss-Newton with Huber weights (k = 2 sigma) on the residuals of `obs`; leaves the last
// residuals, weights and Jacobian in r, w, J. False when a step is not finite.
bool gauss_newton(const std::vector<Obs>& obs, const stereo::RectifiedRig& cam, double sigma_px,
                  cv::Matx33d& R, cv::Vec3d& t, Eigen::VectorXd& r, Eigen::VectorXd& w,
                  Eigen::MatrixXd& J) {
  const Eigen::Index m = r.size();
  Eigen::VectorXd r2(m);
  for (int it = 0; it < 10; ++it) {
    residuals(obs, cam, R, t, sigma_px, r);
    // Huber weights: a few wrong positions do not pull the pose.
    for (Eigen::Index k = 0; k < m; ++k) w[k] = std::abs(r[k]) < 2.0 ? 1.0 : 2.0 / std::abs(r[k]);
    for (int j = 0; j < 6; ++j) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      const double h = j < 3 ? 1e-6 : 1e-7;
      d[j] = h;
      cv::Matx33d Rp;
      cv::Vec3d tp;
      perturb(R, t, d, Rp, tp);
      residuals(obs, cam, Rp, tp, sigma_px, r2);
      J.col(j) = (r2 - r) / h;
    }
    const Eigen::MatrixXd JtW = J.transpose() * w.asDiagonal();
    const Eigen::Matrix<double, 6, 6> N = JtW * J;
    const Eigen::Matrix<double, 6, 1> delta = -N.ldlt().solve(JtW * r);
    if (!delta.allFinite()) return false;
    perturb(R, t, delta, R, t);
    if (delta.head<3>().norm() < 1e-10 && delta.tail<3>().norm() < 1e-10) break;
  }
  return true;
}

// Jacobian (2 x 8) of the image of face point q (mm) under H with respect to H's first eight
// entries (H normalised to H(2,2) = 1).
Eigen::Matrix<double, 2, 8> homography_jacobian(const cv::Matx33d& H, const cv::Point2d& q) {
  const cv::Matx33d Hn = H * (1.0 / H(2, 2));
  const double w = Hn(2, 0) * q.x + Hn(2, 1) * q.y + 1.0;
  const double u = (Hn(0, 0) * q.x + Hn(0, 1) * q.y + Hn(0, 2)) / w;
  const double v = (Hn(1, 0) * q.x + Hn(1, 1) * q.y + Hn(1, 2)) / w;
  Eigen::Matrix<double, 2, 8> g = Eigen::Matrix<double, 2, 8>::Zero();
  g(0, 0) = q.x / w;
  g(0, 1) = q.y / w;
  g(0, 2) = 1.0 / w;
  g(1, 3) = q.x / w;
  g(1, 4) = q.y / w;
  g(1, 5) = 1.0 / w;
  g(0, 6) = -u * q.x / w;
  g(0, 7) = -u * q.y / w;
  g(1, 6) = -v * q.x / w;
  g(1, 7) = -v * q.y / w;
  return g;
}

// An orthonormal basis (2n x 8) of the grid images' displacements that a change of H can make.
Eigen::MatrixXd homography_basis(const cv::Matx33d& H, const std::vector<cv::Point2d>& grid) {
  const Eigen::Index n = static_cast<Eigen::Index>(grid.size());
  Eigen::MatrixXd G(2 * n, 8);
  for (Eigen::Index i = 0; i < n; ++i)
    G.block<2, 8>(2 * i, 0) = homography_jacobian(H, grid[static_cast<size_t>(i)]);
  // Columns scaled to unit length first: the projection does not depend on it, the QR's
  // accuracy does.
  for (Eigen::Index j = 0; j < 8; ++j) G.col(j) /= std::max(1e-300, G.col(j).norm());
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(G);
  return qr.householderQ() * Eigen::MatrixXd::Identity(2 * n, 8);
}

// The covariance of the dense pose fit (unit-weight least squares on the grid's left u, v and
// disparity residuals r with Jacobian J, 3 rows per grid point) from a model of how the two
// homographies err. ECC fits a homography to the whole face; for a texture whose gradients are
// spread evenly over the face its error covariance is s^2 (G^T G)^-1, G the Jacobian of the
// face's image points with respect to the homography, so the grid points' errors are white noise
// of variance s^2 projected onto the 8-dimensional span of G: P = U U^T, U an orthonormal basis.
// The left and the right fit are independent and equally precise (one template, two views), and
// the disparity is left u - right u, so it carries both errors. With B (3n x 16) the map from
// the two fits' 16 coordinates in their bases to the residuals, the residuals' covariance is
// s^2 B B^T: rank 16, not 3n. s^2 comes from the misfit, E[r^T r] = s^2 tr((I - J N^-1 J^T) B B^T)
// (the part of the two fits' error that no rigid pose absorbs, about 10 of the 16 dimensions),
// and the pose's covariance is the sandwich s^2 N^-1 J^T B B^T J N^-1, N = J^T J.
// The misfit sees only what differs between the two fits: an error both share (the template
// against the scene's shading, shadows and highlights, the same in both views' face coordinates)
// moves the pose without a misfit and is not in this covariance (dense_pose_shared_covariance).
Eigen::Matrix<double, 6, 6> dense_pose_covariance_from(const std::vector<cv::Point2d>& grid,
                                                       const cv::Matx33d& H_left,
                                                       const cv::Matx33d& H_right,
                                                       const Eigen::MatrixXd& J,
                                                       const Eigen::VectorXd& r) {
  const Eigen::Index n = static_cast<Eigen::Index>(grid.size());
  const Eigen::MatrixXd Ul = homography_basis(H_left, grid), Ur = homography_basis(H_right, grid);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3 * n, 16);
  for (Eigen::Index i = 0; i < n; ++i) {
    B.block<1, 8>(3 * i, 0) = Ul.row(2 * i);          // left u
    B.block<1, 8>(3 * i + 1, 0) = Ul.row(2 * i + 1);  // left v
    B.block<1, 8>(3 * i + 2, 0) = Ul.row(2 * i);      // disparity: + left u
    B.block<1, 8>(3 * i + 2, 8) = -Ur.row(2 * i);     //            - right u
  }
  const Eigen::Matrix<double, 6, 6> Ninv = (J.transpose() * J).inverse();
  const Eigen::MatrixXd K = Ninv * (J.transpose() * B);  // 6 x 16: the pose's response
  const Eigen::MatrixXd E = B - J * K;                   // 3n x 16: what the misfit sees
  const double dof = E.squaredNorm();
  const double s2 = std::max(r.squaredNorm(), 1e-12) / std::max(dof, 1e-9);
  return s2 * K * K.transpose();
}

// The change of H's normalised first 8 entries (8 x 8) under a perturbation D of the face's
// coordinates, H' = H (I + D), D's first 8 entries free: a fit's error in the face's frame.
Eigen::Matrix<double, 8, 8> face_perturbation_map(const cv::Matx33d& H) {
  const cv::Matx33d Hn = H * (1.0 / H(2, 2));
  Eigen::Matrix<double, 8, 8> M;
  for (int j = 0; j < 8; ++j) {
    cv::Matx33d E = cv::Matx33d::zeros();
    E.val[j] = 1;
    const cv::Matx33d dH = Hn * E;
    for (int i = 0; i < 8; ++i) M(i, j) = dH.val[i] - Hn.val[i] * dH(2, 2);
  }
  return M;
}

// What the two alignments' own covariances (AlignmentCovariances) add to the dense pose's
// covariance: the error both fits share. Each fit's covariance is expressed as a perturbation of
// the face's coordinates (face_perturbation_map); their mean M, scaled by scale^2, is taken as
// common to both views, so that their 16 perturbation coordinates have the covariance
// [[M, M], [M, M]]; B (3n x 16) maps them to the grid's left u, v and disparity errors, and the
// pose's covariance is K S K^T with K = N^-1 J^T B. Such an error moves the pose mostly without a
// misfit (a shared perspective error tilts the face; the disparity, b / z times less sensitive,
// hardly objects), which is why the misfit's covariance does not hold it.
Eigen::Matrix<double, 6, 6> dense_pose_shared_covariance(const std::vector<cv::Point2d>& grid,
                                                         const cv::Matx33d& H_left,
                                                         const cv::Matx33d& H_right,
                                                         const Eigen::MatrixXd& J,
                                                         const AlignmentCovariances& a) {
  const Eigen::Index n = static_cast<Eigen::Index>(grid.size());
  const Eigen::Matrix<double, 8, 8> Ml = face_perturbation_map(H_left);
  const Eigen::Matrix<double, 8, 8> Mr = face_perturbation_map(H_right);
  Eigen::Matrix<double, 8, 8> Cl, Cr;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) {
      Cl(i, j) = a.left(i, j);
      Cr(i, j) = a.right(i, j);
    }
  const Eigen::Matrix<double, 8, 8> Mli = Ml.inverse(), Mri = Mr.inverse();
  const Eigen::Matrix<double, 8, 8> M =
      0.5 * a.scale * a.scale * (Mli * Cl * Mli.transpose() + Mri * Cr * Mri.transpose());
  Eigen::Matrix<double, 16, 16> S;
  S << M, M, M, M;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3 * n, 16);
  for (Eigen::Index i = 0; i < n; ++i) {
    const cv::Point2d& q = grid[static_cast<size_t>(i)];
    const Eigen::Matrix<double, 2, 8> gl = homography_jacobian(H_left, q) * Ml;
    const Eigen::Matrix<double, 2, 8> gr = homography_jacobian(H_right, q) * Mr;
    B.block<1, 8>(3 * i, 0) = gl.row(0);       // left u
    B.block<1, 8>(3 * i + 1, 0) = gl.row(1);   // left v
    B.block<1, 8>(3 * i + 2, 0) = gl.row(0);   // disparity: + left u
    B.block<1, 8>(3 * i + 2, 8) = -gr.row(0);  //            - right u
  }
  const Eigen::Matrix<double, 6, 6> Ninv = (J.transpose() * J).inverse();
  const Eigen::MatrixXd K = Ninv * (J.transpose() * B);  // 6 x 16
  return K * S * K.transpose();
}

Eigen::Matrix<double, 6, 6> dense_pose_covariance(
    const std::vector<Obs>& obs, const cv::Matx33d& H_left, const cv::Matx33d& H_right,
    const Eigen::MatrixXd& J, const Eigen::VectorXd& r, const AlignmentCovariances* alignments) {
  std::vector<cv::Point2d> grid;
  for (const Obs& o : obs) grid.emplace_back(o.Q[0] * 1000.0, o.Q[1] * 1000.0);
  Eigen::Matrix<double, 6, 6> C = dense_pose_covariance_from(grid, H_left, H_right, J, r);
  if (alignments) C += dense_pose_shared_covariance(grid, H_left, H_right, J, *alignments);
  return C;
}

}  // namespace

PoseEstimate estimate_pose(const WorkpieceModel& model, const Detection& det,
                           const std::vector<StereoObservation>& stereo,
                           const std::vector<cv::Point2f>& left_points,
                           const std::vector<int>& left_model_index,
                           const stereo::RectifiedRig& cam) {
  PoseEstimate pe;
  if (stereo.size() < 4) return pe;
  // Face normal: plane through the triangulated points (smallest principal axis).
  std::vector<cv::Vec3d> P;
  cv::Vec3d mean(0, 0, 0);
  for (const auto& s : stereo) {
    P.push_back(triangulate(cam, s.left, s.xr));
    mean += P.back();
  }
  mean *= 1.0 / static_cast<double>(P.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : P) {
    const Eigen::Vector3d d(p[0] - mean[0], p[1] - mean[1], p[2] - mean[2]);
    C += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  if (es.eigenvalues()[1] <= 1e-12) return pe;  // collinear points: no plane
  Eigen::Vector3d ne = es.eigenvectors().col(0);
  cv::Vec3d n(ne[0], ne[1], ne[2]);
  if (n.dot(mean) > 0) n = -n;  // the face looks at the camera
  double sq = 0;
  for (const auto& p : P) sq += std::pow((p - mean).dot(n), 2);
  pe.plane_rms_m = std::sqrt(sq / static_cast<double>(P.size()));
  pe.feature_centroid = mean;

  // In-plane rotation from the homography: the face centre and a point along the face x axis,
  // back-projected onto the plane.
  auto img = [&](double xmm, double ymm) {
    const cv::Vec3d h = det.H * cv::Vec3d(xmm, ymm, 1);
    return cv::Point2d(h[0] / h[2], h[1] / h[2]);
  };
  const double step = 500.0 * model.face_width;  // half the face width, in mm
  const cv::Vec3d A = on_plane(cam, img(0, 0), n, mean);
  cv::Vec3d ax = on_plane(cam, img(step, 0), n, mean) - A;
  ax -= n * ax.dot(n);
  if (cv::norm(ax) < 1e-9) return pe;
  ax = cv::normalize(ax);
  const cv::Vec3d ay = n.cross(ax);
  cv::Matx33d R(ax[0], ay[0], n[0], ax[1], ay[1], n[1], ax[2], ay[2], n[2]);
  cv::Vec3d t = A - n * (model.thickness / 2);

  // Refinement: every inlier's left reprojection and every stereo point's disparity.
  std::vector<Obs> obs;
  std::vector<int> stereo_of(model.object_points.size(), -1);
  for (size_t i = 0; i < stereo.size(); ++i)
    if (stereo[i].model_index >= 0)
      stereo_of[static_cast<size_t>(stereo[i].model_index)] = static_cast<int>(i);
  for (size_t i = 0; i < left_points.size(); ++i) {
    const int mi = left_model_index[i];
    const cv::Point3f& q = model.object_points[static_cast<size_t>(mi)];
    Obs o{cv::Vec3d(q.x, q.y, q.z), left_points[i], -1, 0};
    const int s = stereo_of[static_cast<size_t>(mi)];
    if (s >= 0 && cv::norm(stereo[static_cast<size_t>(s)].left - left_points[i]) < 0.5) {
      o.disparity = left_points[i].x - stereo[static_cast<size_t>(s)].xr;
      o.sigma_d = std::max(0.05, stereo[static_cast<size_t>(s)].disparity_sigma);
    }
    obs.push_back(o);
  }
  if (obs.empty()) {
    // No keypoints (an outline candidate): the stereo points, placed on the face through H.
    const cv::Matx33d Hi = det.H.inv();
    for (const auto& st : stereo) {
      const cv::Vec3d f = Hi * cv::Vec3d(st.left.x, st.left.y, 1);
      obs.push_back({cv::Vec3d(f[0] / f[2] / 1000.0, f[1] / f[2] / 1000.0, model.thickness / 2),
                     st.left, st.left.x - st.xr, std::max(0.05, st.disparity_sigma)});
    }
  }
  const double sigma_px = 1.0;
  int m = 0;
  for (const auto& o : obs) m += o.disparity > 0 ? 3 : 2;
  Eigen::VectorXd r(m), w(m);
  Eigen::MatrixXd J(m, 6);
  if (!gauss_newton(obs, cam, sigma_px, R, t, r, w, J)) return pe;
  residuals(obs, cam, R, t, sigma_px, r);
  double chi2 = 0, left_sq = 0;
  int k = 0;
  for (const auto& o : obs) {
    left_sq += r[k] * r[k] + r[k + 1] * r[k + 1];
    k += o.disparity > 0 ? 3 : 2;
  }
  for (int i = 0; i < m; ++i) chi2 += w[i] * r[i] * r[i];
  const Eigen::MatrixXd JtW = J.transpose() * w.asDiagonal();
  const Eigen::Matrix<double, 6, 6> N = JtW * J;
  const double scale = std::max(1.0, chi2 / std::max(1, m - 6));
  const Eigen::Matrix<double, 6, 6> cov = N.inverse() * scale;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) pe.covariance(i, j) = cov(i, j);
  pe.reprojection_px = std::sqrt(left_sq / static_cast<double>(obs.size())) * sigma_px;
  pe.T_rect_obj = cv::Affine3d(R, t);
  pe.points = static_cast<int>(stereo.size());
  pe.ok = cov.allFinite();
  return pe;
}

PoseEstimate refine_pose_dense(const WorkpieceModel& model, const cv::Matx33d& H_left,
                               const cv::Matx33d& H_right, const stereo::RectifiedRig& cam,
                               const PoseEstimate& initial, double max_rms_px,
                               const AlignmentCovariances* alignments) {
  PoseEstimate pe = initial;
  pe.ok = false;
  if (!initial.ok) return pe;
  // A grid over the face (mm), seen through both homographies.
  const double z = model.thickness / 2;
  std::vector<Obs> obs;
  for (const cv::Point2d& q : face_grid(model, 0.9)) {
    const cv::Vec3d l = H_left * cv::Vec3d(q.x, q.y, 1), r = H_right * cv::Vec3d(q.x, q.y, 1);
    const cv::Point2d pl(l[0] / l[2], l[1] / l[2]);
    const double d = pl.x - r[0] / r[2];
    if (!(d > 0)) return pe;
    obs.push_back({cv::Vec3d(q.x / 1000.0, q.y / 1000.0, z), pl, d, 1.0});
  }
  cv::Matx33d R = initial.T_rect_obj.rotation();
  cv::Vec3d t = initial.T_rect_obj.translation();
  const Eigen::Index m = static_cast<Eigen::Index>(obs.size() * 3);
  Eigen::VectorXd r(m), wt(m);
  Eigen::MatrixXd J(m, 6);
  // Unit weights: left pixels and disparities come from fits of the same precision.
  if (!gauss_newton(obs, cam, 1.0, R, t, r, wt, J)) return pe;
  residuals(obs, cam, R, t, 1.0, r);
  const double rms = std::sqrt(r.squaredNorm() / static_cast<double>(m));
  pe.T_rect_obj = cv::Affine3d(R, t);
  pe.misfit_px = rms;
  pe.ok = std::isfinite(rms) && rms <= max_rms_px;
  const Eigen::Matrix<double, 6, 6> cov =
      dense_pose_covariance(obs, H_left, H_right, J, r, alignments);
  if (pe.ok && cov.allFinite())
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) pe.covariance(i, j) = cov(i, j);
  return pe;
}

namespace {

// The face's corners under T_rect_obj in the left (disparity 0) or right rectified image.
cv::Matx33d homography_from_pose(const WorkpieceModel& model, const cv::Affine3d& T_rect_obj,
                                 const stereo::RectifiedRig& cam, bool right) {
  const double hw = 500.0 * model.face_width, hh = 500.0 * model.face_height;  // mm
  std::vector<cv::Point2f> face, image;
  for (const cv::Point2d q :
       {cv::Point2d(-hw, -hh), cv::Point2d(hw, -hh), cv::Point2d(hw, hh), cv::Point2d(-hw, hh)}) {
    const cv::Vec3d X = T_rect_obj * cv::Vec3d(q.x / 1000.0, q.y / 1000.0, model.thickness / 2);
    if (!(X[2] > 0)) return cv::Matx33d::eye();
    const cv::Point2d p = cam.project(X);
    face.emplace_back(static_cast<float>(q.x), static_cast<float>(q.y));
    image.emplace_back(static_cast<float>(right ? p.x - cam.disparity(X[2]) : p.x),
                       static_cast<float>(p.y));
  }
  cv::Matx33d H;
  cv::getPerspectiveTransform(face, image).convertTo(cv::Mat(3, 3, CV_64F, H.val), CV_64F);
  return H;
}

}  // namespace

cv::Matx33d right_homography_from_pose(const WorkpieceModel& model, const cv::Affine3d& T_rect_obj,
                                       const stereo::RectifiedRig& cam) {
  return homography_from_pose(model, T_rect_obj, cam, true);
}

cv::Matx33d left_homography_from_pose(const WorkpieceModel& model, const cv::Affine3d& T_rect_obj,
                                      const stereo::RectifiedRig& cam) {
  return homography_from_pose(model, T_rect_obj, cam, false);
}

std::optional<cv::Affine3d> left_face_pose(const WorkpieceModel& model, const cv::Matx33d& H_left,
                                           const stereo::RectifiedRig& cam) {
  // The face's corners on its plane z = 0, and their pixels.
  std::vector<cv::Point3f> obj = model.face_corners();
  for (cv::Point3f& q : obj) q.z = 0;
  const std::vector<cv::Point2f> img = face_outline(model, H_left);
  for (const cv::Point2f& p : img)
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return std::nullopt;
  const cv::Matx33d K(cam.focal(), 0, cam.cx(), 0, cam.focal(), cam.cy(), 0, 0, 1);
  cv::Vec3d rvec, tvec;
  if (!cv::solvePnP(obj, img, K, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE))
    return std::nullopt;
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  // The object frame's face plane is z = thickness / 2.
  return cv::Affine3d(R, tvec - R * cv::Vec3d(0, 0, model.thickness / 2));
}

std::vector<StereoObservation> left_face_disparity_guide(const WorkpieceModel& model,
                                                         const cv::Matx33d& H_left,
                                                         const stereo::RectifiedRig& cam) {
  const std::optional<cv::Affine3d> T = left_face_pose(model, H_left, cam);
  if (!T) return {};
  std::vector<StereoObservation> guide;
  for (const cv::Point3f& c : model.face_corners()) {
    const cv::Vec3d X = *T * cv::Vec3d(c.x, c.y, model.thickness / 2);
    if (!(X[2] > 0)) return {};
    const cv::Point2d p = cam.project(X);
    guide.push_back({-1, cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y)),
                     p.x - cam.disparity(X[2]), 0});
  }
  return guide;
}

PoseEstimate refine_pose_left_stereo(const WorkpieceModel& model, const cv::Matx33d& H_left,
                                     const std::vector<StereoObservation>& stereo,
                                     const stereo::RectifiedRig& cam, const PoseEstimate& initial,
                                     double max_rms_px) {
  PoseEstimate pe = initial;
  pe.ok = false;
  if (!initial.ok || stereo.size() < 4) return pe;
  const double z = model.thickness / 2;
  std::vector<Obs> obs;
  // The left aligned face: where the face is in the left image (no depth).
  for (const cv::Point2d& q : face_grid(model, 0.9)) {
    const cv::Vec3d l = H_left * cv::Vec3d(q.x, q.y, 1);
    obs.push_back({cv::Vec3d(q.x / 1000.0, q.y / 1000.0, z), {l[0] / l[2], l[1] / l[2]}, -1, 0});
  }
  // The stereo matches: their face point (through the left homography for grid points, the
  // model's metric point for keypoints) and their disparity.
  const cv::Matx33d Hinv = H_left.inv();
  for (const StereoObservation& s : stereo) {
    cv::Vec3d Q;
    if (s.model_index >= 0 && static_cast<size_t>(s.model_index) < model.object_points.size()) {
      const cv::Point3f& p = model.object_points[static_cast<size_t>(s.model_index)];
      Q = cv::Vec3d(p.x, p.y, p.z);
    } else {
      const cv::Vec3d f = Hinv * cv::Vec3d(s.left.x, s.left.y, 1);
      Q = cv::Vec3d(f[0] / f[2] / 1000.0, f[1] / f[2] / 1000.0, z);
    }
    const double d = s.left.x - s.xr;
    if (d > 0) obs.push_back({Q, cv::Point2d(s.left), d, 1.0});
  }
  cv::Matx33d R = initial.T_rect_obj.rotation();
  cv::Vec3d t = initial.T_rect_obj.translation();
  Eigen::Index m = 0;
  for (const auto& o : obs) m += o.disparity > 0 ? 3 : 2;
  Eigen::VectorXd r(m), w(m);
  Eigen::MatrixXd J(m, 6);
  if (!gauss_newton(obs, cam, 1.0, R, t, r, w, J)) return pe;
  residuals(obs, cam, R, t, 1.0, r);
  double wsq = 0, wsum = 0;
  for (Eigen::Index k = 0; k < m; ++k) {
    wsq += w[k] * r[k] * r[k];
    wsum += w[k];
  }
  const double rms = std::sqrt(wsq / std::max(1e-9, wsum));
  pe.T_rect_obj = cv::Affine3d(R, t);
  pe.misfit_px = rms;
  pe.ok = std::isfinite(rms) && rms <= max_rms_px;
  // Covariance: the misfit as the noise, the information scaled to 6
  // independent residuals for the grid (one homography) plus one per stereo match.
  const Eigen::MatrixXd JtW = J.transpose() * w.asDiagonal();
  const Eigen::Matrix<double, 6, 6> N = JtW * J;
  const double independent = 6.0 + static_cast<double>(stereo.size());
  const double scale = std::max(rms * rms, 1e-6) * static_cast<double>(m) / independent;
  const Eigen::Matrix<double, 6, 6> cov = N.inverse() * scale;
  if (pe.ok && cov.allFinite())
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) pe.covariance(i, j) = cov(i, j);
  pe.ok = pe.ok && cov.allFinite();
  return pe;
}

}  // namespace sg::locate
