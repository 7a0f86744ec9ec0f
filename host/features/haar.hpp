// Haar-wavelet responses on the integral image (internal to the SURF orientation and descriptor).
#pragma once

#include <opencv2/core.hpp>

#include "features/integral_image.hpp"

namespace sg::features::detail {

// Responses of the Haar wavelets of side 2k centred at the pixel corner (x, y): dx = right half
// minus left half, dy = lower half minus upper half. Near the border each half is the mean over
// its part inside the image times the full half area (0 if nothing is inside).
inline void haar(const cv::Mat& sum, int x, int y, int k, float& dx, float& dy) {
  const int rows = sum.rows - 1, cols = sum.cols - 1;
  if (x - k >= 0 && y - k >= 0 && x + k <= cols && y + k <= rows) {
    const int* r0 = sum.ptr<int>(y - k);
    const int* r1 = sum.ptr<int>(y);
    const int* r2 = sum.ptr<int>(y + k);
    // columns x-k, x, x+k on rows y-k, y, y+k
    const int a0 = r0[x - k], a1 = r0[x], a2 = r0[x + k];
    const int b0 = r1[x - k], b2 = r1[x + k];
    const int c0 = r2[x - k], c1 = r2[x], c2 = r2[x + k];
    const int left = c1 - c0 - a1 + a0, right = c2 - c1 - a2 + a1;
    const int top = b2 - b0 - a2 + a0, bottom = c2 - c0 - b2 + b0;
    dx = static_cast<float>(right - left);
    dy = static_cast<float>(bottom - top);
    return;
  }
  const float half = static_cast<float>(2 * k * k);
  int al, ar, at, ab;
  const int l = box_sum_clipped(sum, y - k, x - k, y + k, x, al);
  const int r = box_sum_clipped(sum, y - k, x, y + k, x + k, ar);
  const int t = box_sum_clipped(sum, y - k, x - k, y, x + k, at);
  const int b = box_sum_clipped(sum, y, x - k, y + k, x + k, ab);
  dx = (al > 0 && ar > 0) ? half * (static_cast<float>(r) / ar - static_cast<float>(l) / al) : 0.f;
  dy = (at > 0 && ab > 0) ? half * (static_cast<float>(b) / ab - static_cast<float>(t) / at) : 0.f;
}

// SURF scale s of a keypoint whose size is the filter side L.
inline float surf_scale(const cv::KeyPoint& kp) {
  return 1.2f * kp.size / 9.f;
}

}  // namespace sg::features::detail
