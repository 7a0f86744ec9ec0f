// The dense refinement's covariance against a Monte-Carlo spread: each trial fits both
// homographies (least squares) to the face's image points with independent pixel noise, as an
// alignment of the whole face does, and refines the pose from them; the spread of the poses'
// rotation and translation errors over the trials matches the covariance that refine_pose_dense
// reports for them (it is derived from the misfit of each trial alone).
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "locate/locate_stages.hpp"
#include "stereo/triangulate.hpp"

namespace {

// The homography face mm -> rectified pixel of a camera at (bx, 0, 0) of the rectified frame.
cv::Matx33d face_homography(const sg::stereo::RectifiedRig& cam, const cv::Affine3d& T, double z,
                            double bx) {
  const cv::Matx33d K(cam.focal(), 0, cam.cx(), 0, cam.focal(), cam.cy(), 0, 0, 1);
  const cv::Matx33d R = T.rotation();
  const cv::Vec3d o = R * cv::Vec3d(0, 0, z) + T.translation() - cv::Vec3d(bx, 0, 0);
  const cv::Matx33d M(R(0, 0) / 1000, R(0, 1) / 1000, o[0], R(1, 0) / 1000, R(1, 1) / 1000, o[1],
                      R(2, 0) / 1000, R(2, 1) / 1000, o[2]);
  return K * M;
}

// A homography fitted to the images of a dense grid over the face under H with noise sigma_px.
cv::Matx33d noisy_fit(const cv::Matx33d& H, double w_mm, double h_mm, double sigma_px,
                      std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, sigma_px);
  std::vector<cv::Point2d> src, dst;
  for (int j = 0; j < 24; ++j)
    for (int i = 0; i < 30; ++i) {
      const cv::Point2d q((i / 29.0 - 0.5) * w_mm, (j / 23.0 - 0.5) * h_mm);
      const cv::Vec3d p = H * cv::Vec3d(q.x, q.y, 1);
      src.push_back(q);
      dst.emplace_back(p[0] / p[2] + n(rng), p[1] / p[2] + n(rng));
    }
  cv::Matx33d F;
  cv::findHomography(src, dst, 0).convertTo(cv::Mat(3, 3, CV_64F, F.val), CV_64F);
  return F;
}

// The covariance of noisy_fit's first 8 entries (H(2,2) = 1) for a pixel noise sigma_px, and
// for a noise sigma_mm of the face points themselves (the same for every view of them).
cv::Matx<double, 8, 8> fit_covariance(const cv::Matx33d& H, double w_mm, double h_mm,
                                      double sigma_px, double sigma_mm) {
  const cv::Matx33d Hn = H * (1.0 / H(2, 2));
  Eigen::Matrix<double, 8, 8> N = Eigen::Matrix<double, 8, 8>::Zero();
  Eigen::Matrix<double, 8, 8> Q = Eigen::Matrix<double, 8, 8>::Zero();
  for (int j = 0; j < 24; ++j)
    for (int i = 0; i < 30; ++i) {
      const cv::Point2d q((i / 29.0 - 0.5) * w_mm, (j / 23.0 - 0.5) * h_mm);
      const double w = Hn(2, 0) * q.x + Hn(2, 1) * q.y + 1.0;
      const cv::Vec3d p = Hn * cv::Vec3d(q.x, q.y, 1);
      const double u = p[0] / w, v = p[1] / w;
      Eigen::Matrix<double, 2, 8> g;
      g << q.x / w, q.y / w, 1 / w, 0, 0, 0, -u * q.x / w, -u * q.y / w, 0, 0, 0, q.x / w, q.y / w,
          1 / w, -v * q.x / w, -v * q.y / w;
      // The image displacement of a face point moved by (dx, dy) mm.
      Eigen::Matrix2d A;
      A << Hn(0, 0) - u * Hn(2, 0), Hn(0, 1) - u * Hn(2, 1), Hn(1, 0) - v * Hn(2, 0),
          Hn(1, 1) - v * Hn(2, 1);
      A /= w;
      N += g.transpose() * g;
      Q += g.transpose() * A * A.transpose() * g;
    }
  const Eigen::Matrix<double, 8, 8> Ni = N.inverse();
  const Eigen::Matrix<double, 8, 8> C =
      sigma_px * sigma_px * Ni + sigma_mm * sigma_mm * Ni * Q * Ni;
  cv::Matx<double, 8, 8> out;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) out(i, j) = C(i, j);
  return out;
}

// Left and right fits to the images of the same face points moved by a noise sigma_mm (shared),
// each with its own pixel noise sigma_px.
void noisy_fits(const cv::Matx33d& Hl, const cv::Matx33d& Hr, double w_mm, double h_mm,
                double sigma_px, double sigma_mm, std::mt19937& rng, cv::Matx33d& Fl,
                cv::Matx33d& Fr) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<cv::Point2d> src, dl, dr;
  for (int j = 0; j < 24; ++j)
    for (int i = 0; i < 30; ++i) {
      const cv::Point2d q((i / 29.0 - 0.5) * w_mm, (j / 23.0 - 0.5) * h_mm);
      const cv::Point2d m = q + cv::Point2d(sigma_mm * n(rng), sigma_mm * n(rng));
      const cv::Vec3d pl = Hl * cv::Vec3d(m.x, m.y, 1), pr = Hr * cv::Vec3d(m.x, m.y, 1);
      src.push_back(q);
      dl.emplace_back(pl[0] / pl[2] + sigma_px * n(rng), pl[1] / pl[2] + sigma_px * n(rng));
      dr.emplace_back(pr[0] / pr[2] + sigma_px * n(rng), pr[1] / pr[2] + sigma_px * n(rng));
    }
  cv::findHomography(src, dl, 0).convertTo(cv::Mat(3, 3, CV_64F, Fl.val), CV_64F);
  cv::findHomography(src, dr, 0).convertTo(cv::Mat(3, 3, CV_64F, Fr.val), CV_64F);
}

// Pose errors over trials against the covariance reported for them: the error as the
// perturbation (w, v) that maps the truth onto the estimate, and the traces of the reported
// rotation and translation blocks.
struct Spread {
  double rot_sq = 0, pos_sq = 0, rot_var = 0, pos_var = 0;
  void add(const sg::locate::PoseEstimate& pe, const cv::Affine3d& truth) {
    const cv::Matx33d dR = pe.T_rect_obj.rotation() * truth.rotation().t();
    cv::Vec3d w;
    cv::Rodrigues(dR, w);
    const cv::Vec3d v = pe.T_rect_obj.translation() - dR * truth.translation();
    rot_sq += w.dot(w);
    pos_sq += v.dot(v);
    rot_var += pe.covariance(0, 0) + pe.covariance(1, 1) + pe.covariance(2, 2);
    pos_var += pe.covariance(3, 3) + pe.covariance(4, 4) + pe.covariance(5, 5);
  }
  // RMS error over the RMS reported sigma (of the 3-vectors): 1 for an honest covariance.
  double rot_ratio() const { return std::sqrt(rot_sq / rot_var); }
  double pos_ratio() const { return std::sqrt(pos_sq / pos_var); }
};

TEST(DensePoseSigma, MatchesTheMonteCarloSpreadOfTheHomographiesNoise) {
  const sg::stereo::RectifiedRig cam(620.0, 320.0, 240.0, 0.06);
  sg::locate::WorkpieceModel model;
  model.face_width = 0.10;
  model.face_height = 0.08;
  model.thickness = 0.03;
  const double z = model.thickness / 2;
  for (const double depth : {0.5, 1.0}) {
    cv::Matx33d R;
    cv::Rodrigues(cv::Vec3d(CV_PI * 0.75, 0.3, 0.2), R);  // the face tilted towards the camera
    const cv::Affine3d truth(R, cv::Vec3d(0.05, -0.03, depth));
    const cv::Matx33d Hl = face_homography(cam, truth, z, 0.0);
    const cv::Matx33d Hr = face_homography(cam, truth, z, cam.baseline());
    sg::locate::PoseEstimate initial;
    initial.ok = true;
    initial.T_rect_obj = truth;
    std::mt19937 rng(15);
    const int trials = 300;
    Spread sp;
    int used = 0;
    for (int k = 0; k < trials; ++k) {
      const cv::Matx33d nl = noisy_fit(Hl, 100.0, 80.0, 0.3, rng);
      const cv::Matx33d nr = noisy_fit(Hr, 100.0, 80.0, 0.3, rng);
      const sg::locate::PoseEstimate pe =
          sg::locate::refine_pose_dense(model, nl, nr, cam, initial, 5.0);
      ASSERT_TRUE(pe.ok);
      sp.add(pe, truth);
      ++used;
    }
    // 300 trials leave a few per cent of scatter.
    const double rot_ratio = sp.rot_ratio(), pos_ratio = sp.pos_ratio();
    EXPECT_GT(rot_ratio, 0.85) << "depth " << depth;
    EXPECT_LT(rot_ratio, 1.15) << "depth " << depth;
    EXPECT_GT(pos_ratio, 0.85) << "depth " << depth;
    EXPECT_LT(pos_ratio, 1.15) << "depth " << depth;
    std::printf("depth %.1f m: rotation RMS error / sigma %.3f, translation %.3f (%d trials)\n",
                depth, rot_ratio, pos_ratio, used);
  }
}

// With an error both fits share, which the misfit cannot see: the face points moved by a noise
// common to both views (as a template that differs from the scene moves both alignments alike)
// and a smaller pixel noise each. Given that shared error's covariance (AlignmentCovariances),
// refine_pose_dense adds it to the misfit's and matches the spread; the misfit's alone is too
// small.
TEST(DensePoseSigma, FromTheAlignmentsCovariancesWithAnErrorBothShare) {
  const sg::stereo::RectifiedRig cam(620.0, 320.0, 240.0, 0.06);
  sg::locate::WorkpieceModel model;
  model.face_width = 0.10;
  model.face_height = 0.08;
  model.thickness = 0.03;
  const double z = model.thickness / 2;
  cv::Matx33d R;
  cv::Rodrigues(cv::Vec3d(CV_PI * 0.75, 0.3, 0.2), R);
  for (const double depth : {0.5, 1.0}) {
    const cv::Affine3d truth(R, cv::Vec3d(0.05, -0.03, depth));
    const cv::Matx33d Hl = face_homography(cam, truth, z, 0.0);
    const cv::Matx33d Hr = face_homography(cam, truth, z, cam.baseline());
    sg::locate::PoseEstimate initial;
    initial.ok = true;
    initial.T_rect_obj = truth;
    // Pixel noise 0.1 px, face noise 0.5 mm (a fraction of a pixel at these depths).
    const double sigma_px = 0.1, sigma_mm = 0.5;
    sg::locate::AlignmentCovariances ac;
    ac.left = fit_covariance(Hl, 100.0, 80.0, 0, sigma_mm);
    ac.right = fit_covariance(Hr, 100.0, 80.0, 0, sigma_mm);
    std::mt19937 rng(16);
    Spread sp, misfit;  // the same errors against the new sigma and the misfit's alone
    const int trials = 300;
    for (int k = 0; k < trials; ++k) {
      cv::Matx33d nl, nr;
      noisy_fits(Hl, Hr, 100.0, 80.0, sigma_px, sigma_mm, rng, nl, nr);
      const sg::locate::PoseEstimate pe =
          sg::locate::refine_pose_dense(model, nl, nr, cam, initial, 5.0, &ac);
      const sg::locate::PoseEstimate old =
          sg::locate::refine_pose_dense(model, nl, nr, cam, initial, 5.0);
      ASSERT_TRUE(pe.ok && old.ok);
      sp.add(pe, truth);
      sg::locate::PoseEstimate same_error = old;
      same_error.T_rect_obj = pe.T_rect_obj;
      misfit.add(same_error, truth);
    }
    const double rot_ratio = sp.rot_ratio(), pos_ratio = sp.pos_ratio();
    std::printf(
        "depth %.1f m: rotation RMS error / sigma %.3f, translation %.3f "
        "(misfit alone: rotation %.3f)\n",
        depth, rot_ratio, pos_ratio, misfit.rot_ratio());
    EXPECT_GT(rot_ratio, 0.8) << "depth " << depth;
    EXPECT_LT(rot_ratio, 1.25) << "depth " << depth;
    EXPECT_GT(pos_ratio, 0.8) << "depth " << depth;
    EXPECT_LT(pos_ratio, 1.25) << "depth " << depth;
    // The misfit alone does not see the shared error: its sigma is too small.
    EXPECT_GT(misfit.rot_ratio(), 1.25) << "depth " << depth;
  }
}

}  // namespace
