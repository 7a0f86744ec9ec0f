// The dense refinement's covariance against a Monte-Carlo spread: each trial fits both
// homographies (least squares) to the face's image points with independent pixel noise, as an
// alignment of the whole face does, and refines the pose from them; the spread of the poses'
// rotation and translation errors over the trials matches the covariance that refine_pose_dense
// reports for them (it is derived from the misfit of each trial alone).
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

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
    double rot_sq = 0, pos_sq = 0, rot_var = 0, pos_var = 0;
    int used = 0;
    for (int k = 0; k < trials; ++k) {
      const cv::Matx33d nl = noisy_fit(Hl, 100.0, 80.0, 0.3, rng);
      const cv::Matx33d nr = noisy_fit(Hr, 100.0, 80.0, 0.3, rng);
      const sg::locate::PoseEstimate pe =
          sg::locate::refine_pose_dense(model, nl, nr, cam, initial, 5.0);
      ASSERT_TRUE(pe.ok);
      // The error as the perturbation (w, v) that maps the truth onto the estimate.
      const cv::Matx33d dR = pe.T_rect_obj.rotation() * R.t();
      cv::Vec3d w;
      cv::Rodrigues(dR, w);
      const cv::Vec3d v = pe.T_rect_obj.translation() - dR * truth.translation();
      rot_sq += w.dot(w);
      pos_sq += v.dot(v);
      rot_var += pe.covariance(0, 0) + pe.covariance(1, 1) + pe.covariance(2, 2);
      pos_var += pe.covariance(3, 3) + pe.covariance(4, 4) + pe.covariance(5, 5);
      ++used;
    }
    // RMS error over the RMS reported sigma (of the 3-vectors): 1 for an honest covariance; 300
    // trials leave a few per cent of scatter.
    const double rot_ratio = std::sqrt(rot_sq / rot_var), pos_ratio = std::sqrt(pos_sq / pos_var);
    EXPECT_GT(rot_ratio, 0.85) << "depth " << depth;
    EXPECT_LT(rot_ratio, 1.15) << "depth " << depth;
    EXPECT_GT(pos_ratio, 0.85) << "depth " << depth;
    EXPECT_LT(pos_ratio, 1.15) << "depth " << depth;
    std::printf("depth %.1f m: rotation RMS error / sigma %.3f, translation %.3f (%d trials)\n",
                depth, rot_ratio, pos_ratio, used);
  }
}

}  // namespace
