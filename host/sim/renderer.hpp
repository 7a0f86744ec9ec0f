// Ray-casting renderer of a SimScene for a calibrated stereo rig. Every pixel's ray is the exact
// inverse of OpenCV's projection with lens distortion (cv::undistortPoints, iterated to 1e-12),
// so a scene point X renders where cv::projectPoints(X, K, D) puts it: ground truth is exact.
// Shading is Lambertian (view independent, so both cameras see the same brightness up to their
// gains), with, when the scene's Lighting asks for them, shadows cast by the objects (a shadow
// ray towards the light from every lit point) and a Blinn-Phong highlight on the objects (view
// dependent: the two cameras see it in different places). Textures are mip-mapped; blur and
// Gaussian noise are applied last.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/core/affine.hpp>

#include <memory>

#include "calib/stereo_calibration.hpp"
#include "sim/scene.hpp"
#include "sim/textures.hpp"

namespace sg::sim {

struct RenderedPair {
  cv::Mat left, right;  // 8-bit BGR, raw (distorted) camera images
};

// A chessboard (or any planar board drawn with `inner_cols` x `inner_rows` inner corners).
struct BoardSpec {
  int inner_cols = 9, inner_rows = 6;
  double square_m = 0.025;
  // Board frame: z = 0 on the board, inner corner (i, j) at ((i + 1) s, (j + 1) s, 0), and a
  // white margin of one square around the (cols + 1) x (rows + 1) squares.
  cv::Point3d corner(int i, int j) const { return {(i + 1) * square_m, (j + 1) * square_m, 0}; }
};

class StereoRenderer {
 public:
  // Precomputes one ray per pixel for each camera (the calibration's image size).
  StereoRenderer(const calib::StereoCalibration& calib, std::shared_ptr<const TextureSet> textures);

  // Renders the scene; `frame` varies the noise (same scene, new noise per frame).
  // supersample: rays per pixel side (1 = one ray per pixel, 2 = 4 rays, ...).
  RenderedPair render(const SimScene& scene, uint64_t frame = 0, int supersample = 1) const;

  // Renders a board at T_cam_board (left camera frame) in front of a plain background.
  RenderedPair render_board(const BoardSpec& board, const cv::Affine3d& T_cam_board,
                            const SimScene& look, uint64_t frame = 0, int supersample = 3) const;

  const calib::StereoCalibration& calibration() const { return calib_; }

 private:
  struct Camera {
    cv::Mat rays;             // CV_64FC2: undistorted normalised (x, y) per pixel, z = 1
    cv::Affine3d T_left_cam;  // this camera in the left camera frame
  };
  cv::Mat render_view(const Camera& cam, const SimScene& scene, const BoardSpec* board,
                      const cv::Affine3d* T_cam_board, int supersample) const;
  cv::Mat finish(const cv::Mat& linear, const SimScene& scene, double gain,
                 uint64_t noise_seed) const;

  calib::StereoCalibration calib_;
  std::shared_ptr<const TextureSet> tex_;
  Camera cams_[2];
};

}  // namespace sg::sim
