// SURF, after Bay, Ess, Tuytelaars, Van Gool, "Speeded-Up Robust Features", CVIU 110(3), 2008.
//
// Detection (Fast-Hessian), step by step — each step is a function you can test or time alone:
//   integral_image()      (integral_image.hpp)  8-bit image -> exact int32 integral image
//   hessian_layer()       (hessian.hpp)         one filter size -> det(H) map on a sample grid
//   find_extrema()        3x3x3 non-maximum suppression over three layers of one octave
//   refine_extremum()     sub-pixel / sub-scale position by a 3-D quadratic fit
//   select_keypoints()    keypoint budget: the best N by response, spread over the image
// Description:
//   assign_surf_orientations()   dominant Haar-wavelet direction in a sliding 60-degree window
//   describe_surf()               64-D (or 128-D extended) Haar-wavelet descriptor
//
// Keypoint convention (cv::KeyPoint): pt in pixels (pixel centres at integers); size = the
// interpolated filter side L in pixels (9 at the finest scale); the SURF scale is s = 1.2 L / 9;
// response = det(H) (intensities 0..255); octave = octave index; class_id = sign of the
// Laplacian (1 where Dxx + Dyy >= 0, a dark blob on a bright ground, else 0); angle in degrees,
// OpenCV convention (clockwise on screen, [0, 360)), -1 until an orientation is assigned.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "features/hessian.hpp"

namespace sg::features {

struct SurfOptions {
  float hessian_threshold = 40.f;  // on det(H) of 0..255 intensities (larger: fewer keypoints)
  int octaves = 4;                 // 1..5; octave o has filters surf_filter_size(o, 0..3)
  int initial_step = 1;            // sampling interval of octave 0 (doubles every octave)
  bool extended = false;           // 128-D descriptor instead of 64-D
  bool upright = false;            // U-SURF: no orientation (angle 0)
};

// A 3x3x3 local maximum of det(H) above the threshold: sample (x, y) of the middle layer.
struct ScaleSpaceExtremum {
  int x = 0, y = 0;
};

// Smallest image side the detector accepts: the finest octave's largest filter (27) plus room
// for the 3x3 neighbourhood.
int surf_min_image_side(const SurfOptions& options = {});

// Appends to `out` every sample of `mid` whose det(H) exceeds `threshold` and all 26 neighbours
// in `below`, `mid` and `above` (same sampling grid, growing filter sizes).
void find_extrema(const ResponseLayer& below, const ResponseLayer& mid, const ResponseLayer& above,
                  float threshold, std::vector<ScaleSpaceExtremum>& out);

// Fits a 3-D quadratic to det(H) around `e` (x, y and filter size) and writes the interpolated
// keypoint. Returns false when the fitted peak lies more than one sample away (unstable).
bool refine_extremum(const ResponseLayer& below, const ResponseLayer& mid,
                     const ResponseLayer& above, const ScaleSpaceExtremum& e, int octave,
                     cv::KeyPoint& kp);

// Keeps at most `max_keypoints` (0 = all): the strongest of each cell of a grid over the image
// first, then the strongest of the rest, so the kept set covers the image.
void select_keypoints(std::vector<cv::KeyPoint>& keypoints, int max_keypoints, cv::Size image);

// The Fast-Hessian detector with its reusable buffers (integral image, response layers).
// Not thread-safe: use one per thread. detect() allocates only when the image grows beyond every
// earlier one (or the size given to reserve()).
class SurfDetector {
 public:
  explicit SurfDetector(const SurfOptions& options = {}) : options_(options) {}
  const SurfOptions& options() const { return options_; }

  // Detects keypoints in an 8-bit grey image (angle left at -1). Throws std::invalid_argument for
  // an empty, non-grey or too small image. The integral image stays available in integral().
  void detect(const cv::Mat& gray, std::vector<cv::KeyPoint>& keypoints, int max_keypoints = 0);
  const cv::Mat& integral() const { return sum_; }
  // Allocates the buffers for images up to `image` (a detect() on a blank image of that size).
  void reserve(cv::Size image);

 private:
  SurfOptions options_;
  cv::Mat sum_, sum_storage_;  // sum_: a view of sum_storage_
  std::vector<ResponseLayer> layers_;
  std::vector<ScaleSpaceExtremum> extrema_;
};

// Sets kp.angle of every keypoint: Haar responses (side 4s) at the samples within 6s, weighted by
// a Gaussian (sigma 2s); the orientation is that of the longest sum vector over a window of
// pi/3 sliding around the circle. `sum` is the integral image of the same image.
void assign_surf_orientations(const cv::Mat& sum, std::vector<cv::KeyPoint>& keypoints);

// The orientation of one keypoint in degrees (OpenCV convention), as above.
float surf_orientation(const cv::Mat& sum, const cv::KeyPoint& kp);

// SURF descriptors, one CV_32F row per keypoint (64 or 128 columns), unit length: a 20s square
// window oriented along kp.angle (axis-aligned when angle < 0), 4x4 sub-regions of 5x5 samples,
// Haar responses (side 2s) rotated into the window frame, Gaussian weight (sigma 3.3s);
// per sub-region sum dx, sum dy, sum |dx|, sum |dy| (extended: each split by the sign of the
// other component). Keypoints near the border are kept (responses are clipped to the image).
void describe_surf(const cv::Mat& sum, const std::vector<cv::KeyPoint>& keypoints, bool extended,
                   cv::Mat& descriptors);

}  // namespace sg::features
