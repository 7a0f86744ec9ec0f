// Fast-Hessian responses (Bay et al. 2008, sec. 3): box-filter approximations Dxx, Dyy, Dxy of the
// Gaussian second derivatives, evaluated on the full-size integral image, and the approximated
// determinant det(H) = Dxx*Dyy - (0.9*Dxy)^2 ("Workpiece Recognition and Grasping System Based on
// Binocular Stereo Vision", eq. 2).
#pragma once

#include <opencv2/core.hpp>

namespace sg::features {

// One layer of the scale space: the determinant map of one filter size, sampled every `step`
// pixels. Sample (i, j) sits at pixel (x = j*step, y = i*step). Samples whose filter does not fit
// in the image are 0.
struct ResponseLayer {
  int filter_size = 0;  // L: 9, 15, 21, ... (odd, multiple of 3)
  int step = 1;         // sampling interval in pixels
  cv::Rect valid;       // samples (columns x, rows y) whose filter fits inside the image
  cv::Mat det;          // CV_32F, ceil(rows/step) x ceil(cols/step): det(H) normalised by L^4
  cv::Mat laplacian;    // CV_8U, 1 where Dxx + Dyy >= 0 (bright-on-dark blob sign), else 0
  cv::Mat det_storage, laplacian_storage;  // det and laplacian are views of these (reuse())
};

// Filter size of layer `layer` (0..) of octave `octave` (0..): 3 * (2^(octave+1) * (layer+1) + 1),
// i.e. 9, 15, 21, 27 | 15, 27, 39, 51 | 27, 51, 75, 99 | ...
int surf_filter_size(int octave, int layer);

// Fills `out` (buffers reused) with the responses of filter size `filter_size` (odd multiple of 3,
// >= 9) sampled every `step` pixels, over the integral image `sum` (from integral_image()).
// SIMD (OpenCV universal intrinsics) for steps 1 and 2; rows split with cv::parallel_for_.
void hessian_layer(const cv::Mat& sum, int filter_size, int step, ResponseLayer& out);

// The same response at one pixel, computed directly (reference for tests; slow).
float hessian_at(const cv::Mat& sum, int filter_size, int x, int y, bool* laplacian = nullptr);

}  // namespace sg::features
