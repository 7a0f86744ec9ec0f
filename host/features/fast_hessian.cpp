// Fast-Hessian detection: scale space, 3x3x3 non-maximum suppression, 3-D interpolation, budget.
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "features/integral_image.hpp"
#include "features/reusable_buffer.hpp"
#include "features/surf.hpp"

namespace sg::features {
namespace {

constexpr int kLayersPerOctave = 4;

inline float at(const ResponseLayer& l, int y, int x) {
  return l.det.at<float>(y, x);
}

// True when v is larger than the 9 values of the 3x3 block of `l` centred at (y, x).
inline bool above_block(const cv::Mat& l, int y, int x, float v) {
  for (int dy = -1; dy <= 1; ++dy) {
    const float* r = l.ptr<float>(y + dy) + x;
    if (!(v > r[-1] && v > r[0] && v > r[1])) return false;
  }
  return true;
}

inline bool is_extremum(const ResponseLayer& b, const ResponseLayer& m, const ResponseLayer& a,
                        int y, int x, float v) {
  const float* r0 = m.det.ptr<float>(y - 1) + x;
  const float* r1 = m.det.ptr<float>(y) + x;
  const float* r2 = m.det.ptr<float>(y + 1) + x;
  if (!(v > r0[-1] && v > r0[0] && v > r0[1] && v > r1[-1] && v > r1[1] && v > r2[-1] &&
        v > r2[0] && v > r2[1]))
    return false;
  return above_block(b.det, y, x, v) && above_block(a.det, y, x, v);
}

}  // namespace

int surf_min_image_side(const SurfOptions& options) {
  return surf_filter_size(0, kLayersPerOctave - 1) + 2 * std::max(1, options.initial_step) + 1;
}

void find_extrema(const ResponseLayer& below, const ResponseLayer& mid, const ResponseLayer& above,
                  float threshold, std::vector<ScaleSpaceExtremum>& out) {
  const cv::Rect v = above.valid;  // the largest filter has the smallest valid area
  const int y0 = v.y + 1, y1 = v.y + v.height - 1, x0 = v.x + 1, x1 = v.x + v.width - 1;
  for (int y = y0; y < y1; ++y) {
    const float* row = mid.det.ptr<float>(y);
    int x = x0;
#if CV_SIMD128
    const cv::v_float32x4 t = cv::v_setall_f32(threshold);
    for (; x + 4 <= x1; x += 4) {
      if (!cv::v_check_any(cv::v_load(row + x) > t)) continue;
      for (int k = x; k < x + 4; ++k)
        if (row[k] > threshold && is_extremum(below, mid, above, y, k, row[k]))
          out.push_back({k, y});
    }
#endif
    for (; x < x1; ++x)
      if (row[x] > threshold && is_extremum(below, mid, above, y, x, row[x])) out.push_back({x, y});
  }
}

bool refine_extremum(const ResponseLayer& below, const ResponseLayer& mid,
                     const ResponseLayer& above, const ScaleSpaceExtremum& e, int octave,
                     cv::KeyPoint& kp) {
  const int x = e.x, y = e.y;
  const double v = at(mid, y, x);
  const double dx = 0.5 * (at(mid, y, x + 1) - at(mid, y, x - 1));
  const double dy = 0.5 * (at(mid, y + 1, x) - at(mid, y - 1, x));
  const double ds = 0.5 * (at(above, y, x) - at(below, y, x));
  const double dxx = at(mid, y, x + 1) + at(mid, y, x - 1) - 2 * v;
  const double dyy = at(mid, y + 1, x) + at(mid, y - 1, x) - 2 * v;
  const double dss = at(above, y, x) + at(below, y, x) - 2 * v;
  const double dxy = 0.25 * (at(mid, y + 1, x + 1) - at(mid, y + 1, x - 1) - at(mid, y - 1, x + 1) +
                             at(mid, y - 1, x - 1));
  const double dxs = 0.25 * (at(above, y, x + 1) - at(above, y, x - 1) - at(below, y, x + 1) +
                             at(below, y, x - 1));
  const double dys = 0.25 * (at(above, y + 1, x) - at(above, y - 1, x) - at(below, y + 1, x) +
                             at(below, y - 1, x));
  const cv::Matx33d H(dxx, dxy, dxs, dxy, dyy, dys, dxs, dys, dss);
  const cv::Vec3d g(dx, dy, ds);
  cv::Vec3d o;
  if (!cv::solve(H, -g, o, cv::DECOMP_LU)) return false;
  if (std::abs(o[0]) > 1.0 || std::abs(o[1]) > 1.0 || std::abs(o[2]) > 1.0) return false;
  const int step = mid.step;
  const double size = mid.filter_size + o[2] * (above.filter_size - mid.filter_size);
  kp.pt = cv::Point2f(static_cast<float>((x + o[0]) * step), static_cast<float>((y + o[1]) * step));
  kp.size = static_cast<float>(size);
  kp.angle = -1.f;
  kp.response = static_cast<float>(v + 0.5 * g.dot(o));
  kp.octave = octave;
  kp.class_id = mid.laplacian.at<unsigned char>(y, x);
  return true;
}

void select_keypoints(std::vector<cv::KeyPoint>& keypoints, int max_keypoints, cv::Size image) {
  if (max_keypoints <= 0 || static_cast<int>(keypoints.size()) <= max_keypoints) return;
  std::sort(keypoints.begin(), keypoints.end(),
            [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
  constexpr int kGrid = 8;
  const int quota = std::max(1, 2 * max_keypoints / (kGrid * kGrid));
  std::vector<int> count(kGrid * kGrid, 0);
  std::vector<cv::KeyPoint> kept, rest;
  kept.reserve(max_keypoints);
  for (const cv::KeyPoint& kp : keypoints) {
    const int cx =
        std::clamp(static_cast<int>(kp.pt.x * kGrid / std::max(1, image.width)), 0, kGrid - 1);
    const int cy =
        std::clamp(static_cast<int>(kp.pt.y * kGrid / std::max(1, image.height)), 0, kGrid - 1);
    int& c = count[cy * kGrid + cx];
    if (c < quota) {
      ++c;
      kept.push_back(kp);
    } else {
      rest.push_back(kp);
    }
  }
  if (static_cast<int>(kept.size()) > max_keypoints) kept.resize(max_keypoints);
  for (size_t i = 0; i < rest.size() && static_cast<int>(kept.size()) < max_keypoints; ++i)
    kept.push_back(rest[i]);
  keypoints.swap(kept);
}

void SurfDetector::detect(const cv::Mat& gray, std::vector<cv::KeyPoint>& keypoints,
                          int max_keypoints) {
  keypoints.clear();
  if (gray.empty()) throw std::invalid_argument("SURF: empty image");
  if (gray.type() != CV_8UC1) throw std::invalid_argument("SURF: expected an 8-bit grey image");
  const int min_side = surf_min_image_side(options_);
  if (gray.rows < min_side || gray.cols < min_side)
    throw std::invalid_argument("SURF: image " + std::to_string(gray.cols) + "x" +
                                std::to_string(gray.rows) + " is smaller than the " +
                                std::to_string(min_side) + " px the filters need");
  const int octaves = std::clamp(options_.octaves, 1, 6);
  const int step0 = std::max(1, options_.initial_step);
  sum_ = reuse(sum_storage_, gray.rows + 1, gray.cols + 1, CV_32S);
  integral_image(gray, sum_);
  layers_.resize(static_cast<size_t>(octaves) * kLayersPerOctave);
  for (int o = 0; o < octaves; ++o) {
    const int step = step0 << o;
    ResponseLayer* l = &layers_[static_cast<size_t>(o) * kLayersPerOctave];
    for (int k = 0; k < kLayersPerOctave; ++k)
      hessian_layer(sum_, surf_filter_size(o, k), step, l[k]);
    if (l[kLayersPerOctave - 1].valid.width < 3 || l[kLayersPerOctave - 1].valid.height < 3) break;
    for (int k = 1; k + 1 < kLayersPerOctave; ++k) {
      extrema_.clear();
      find_extrema(l[k - 1], l[k], l[k + 1], options_.hessian_threshold, extrema_);
      cv::KeyPoint kp;
      for (const ScaleSpaceExtremum& e : extrema_)
        if (refine_extremum(l[k - 1], l[k], l[k + 1], e, o, kp) && kp.pt.x >= 0 && kp.pt.y >= 0 &&
            kp.pt.x <= gray.cols - 1 && kp.pt.y <= gray.rows - 1)
          keypoints.push_back(kp);
    }
  }
  select_keypoints(keypoints, max_keypoints, gray.size());
}

void SurfDetector::reserve(cv::Size image) {
  std::vector<cv::KeyPoint> none;
  detect(cv::Mat::zeros(image, CV_8UC1), none);
}

}  // namespace sg::features
