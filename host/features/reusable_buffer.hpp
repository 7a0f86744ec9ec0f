// A buffer that keeps its largest allocation: a smaller image reuses it instead of reallocating
// (cv::Mat::create frees and allocates on every change of size, e.g. every tracking region).
//
//   cv::Mat storage;                                           // kept between calls
//   cv::Mat m = sg::features::reuse(storage, rows, cols, CV_32F);   // continuous rows x cols view
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>

namespace sg::features {

// A continuous rows x cols matrix of `type` on `storage` (one row, grown when too small or of
// another type). The view shares the storage: it is valid until the next reuse() of it.
inline cv::Mat reuse(cv::Mat& storage, int rows, int cols, int type) {
  const int n = rows * cols;
  if (n <= 0) return cv::Mat(std::max(rows, 0), std::max(cols, 0), type);
  if (storage.empty() || storage.type() != type || storage.cols < n) storage.create(1, n, type);
  return storage.colRange(0, n).reshape(0, rows);
}

}  // namespace sg::features
