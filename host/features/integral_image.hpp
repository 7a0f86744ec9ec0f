// Integral image and box sums: the exact, constant-time area sums every SURF/FREAK filter uses.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>

namespace sg::features {

// Largest image (in pixels) whose 8-bit integral image is exact in int32: 255 * N < 2^31.
inline constexpr long kMaxIntegralPixels = 8'421'504;

// sum(r, c) = sum of gray(0..r-1, 0..c-1). `sum` is (rows+1) x (cols+1) CV_32S: the cheapest exact
// type for 8-bit images up to kMaxIntegralPixels. `gray` must be CV_8UC1. Reuses `sum`'s buffer.
// Throws std::invalid_argument on a wrong type or an image too large.
void integral_image(const cv::Mat& gray, cv::Mat& sum);

// Sum of the pixels in rows [r0, r1) and columns [c0, c1); no bounds checks.
inline int box_sum(const cv::Mat& sum, int r0, int c0, int r1, int c1) {
  const int* a = sum.ptr<int>(r0);
  const int* b = sum.ptr<int>(r1);
  return b[c1] - b[c0] - a[c1] + a[c0];
}

// As box_sum, with the box clipped to the image; returns the clipped area in `area` (may be 0).
inline int box_sum_clipped(const cv::Mat& sum, int r0, int c0, int r1, int c1, int& area) {
  const int rows = sum.rows - 1, cols = sum.cols - 1;
  r0 = r0 < 0 ? 0 : (r0 > rows ? rows : r0);
  r1 = r1 < 0 ? 0 : (r1 > rows ? rows : r1);
  c0 = c0 < 0 ? 0 : (c0 > cols ? cols : c0);
  c1 = c1 < 0 ? 0 : (c1 > cols ? cols : c1);
  area = (r1 - r0) * (c1 - c0);
  return area > 0 ? box_sum(sum, r0, c0, r1, c1) : 0;
}

}  // namespace sg::features
