#include "features/hessian.hpp"
#include "features/reusable_buffer.hpp"

#include <opencv2/core/hal/intrin.hpp>

#include <algorithm>
#include <stdexcept>

#include "features/integral_image.hpp"

namespace sg::features {
namespace {

constexpr float kDxyWeight2 = 0.81f;  // 0.9^2

// Integral-image offsets of the three filters around a centre, relative to that centre.
struct FilterGeometry {
  int b;  // half size: (L - 1) / 2
  int l;  // lobe: L / 3
  int m;  // half of the middle lobe: (l - 1) / 2
  float inv_area2;

  explicit FilterGeometry(int L) : b((L - 1) / 2), l(L / 3), m((L / 3 - 1) / 2) {
    const float inv_area = 1.f / static_cast<float>(L * L);
    inv_area2 = inv_area * inv_area;
  }
};

// Row pointers into the integral image needed for the sample row centred at y.
struct RowPtrs {
  // Dyy: rows y-b, y+b+1 (whole), y-m, y+m+1 (middle lobe); columns x-l+1 .. x+l.
  const int *yy0, *yy1, *ym0, *ym1;
  // Dxx: rows y-l+1, y+l; columns x-b .. x+b+1 (whole), x-m .. x+m+1 (middle lobe).
  const int *xx0, *xx1;
  // Dxy: rows y-l, y, y+1, y+l+1; columns x-l, x, x+1, x+l+1.
  const int *xy0, *xy1, *xy2, *xy3;

  RowPtrs(const cv::Mat& sum, const FilterGeometry& g, int y)
      : yy0(sum.ptr<int>(y - g.b)),
        yy1(sum.ptr<int>(y + g.b + 1)),
        ym0(sum.ptr<int>(y - g.m)),
        ym1(sum.ptr<int>(y + g.m + 1)),
        xx0(sum.ptr<int>(y - g.l + 1)),
        xx1(sum.ptr<int>(y + g.l)),
        xy0(sum.ptr<int>(y - g.l)),
        xy1(sum.ptr<int>(y)),
        xy2(sum.ptr<int>(y + 1)),
        xy3(sum.ptr<int>(y + g.l + 1)) {}
};

inline int rect(const int* r0, const int* r1, int c0, int c1) {
  return r1[c1] - r1[c0] - r0[c1] + r0[c0];
}

// Scalar response at column x of the row described by `p`.
inline float response(const RowPtrs& p, const FilterGeometry& g, int x, unsigned char& lap) {
  const int dyy =
      rect(p.yy0, p.yy1, x - g.l + 1, x + g.l) - 3 * rect(p.ym0, p.ym1, x - g.l + 1, x + g.l);
  const int dxx =
      rect(p.xx0, p.xx1, x - g.b, x + g.b + 1) - 3 * rect(p.xx0, p.xx1, x - g.m, x + g.m + 1);
  const int dxy = rect(p.xy0, p.xy1, x - g.l, x) + rect(p.xy2, p.xy3, x + 1, x + g.l + 1) -
                  rect(p.xy0, p.xy1, x + 1, x + g.l + 1) - rect(p.xy2, p.xy3, x - g.l, x);
  lap = (dxx + dyy) >= 0 ? 1 : 0;
  const float fxx = static_cast<float>(dxx), fyy = static_cast<float>(dyy),
              fxy = static_cast<float>(dxy);
  return (fxx * fyy - kDxyWeight2 * fxy * fxy) * g.inv_area2;
}

#if CV_SIMD128
// Loads 4 values at columns x, x+step, x+2*step, x+3*step (step 1 or 2).
template <int Step>
inline cv::v_int32x4 load_cols(const int* row, int x) {
  if constexpr (Step == 1) {
    return cv::v_load(row + x);
  } else {
    cv::v_int32x4 even, odd;
    cv::v_load_deinterleave(row + x, even, odd);
    return even;
  }
}

template <int Step>
inline cv::v_int32x4 rect4(const int* r0, const int* r1, int c0, int c1) {
  return load_cols<Step>(r1, c1) - load_cols<Step>(r1, c0) - load_cols<Step>(r0, c1) +
         load_cols<Step>(r0, c0);
}

// Computes samples from j0 on, 4 at a time, while a whole block of 4 fits; returns the next j.
template <int Step>
inline int response_row_simd(const RowPtrs& p, const FilterGeometry& g, int j0, int j1,
                             int sum_cols, float* det, unsigned char* lap) {
  const cv::v_int32x4 three = cv::v_setall_s32(3);
  const cv::v_float32x4 w = cv::v_setall_f32(kDxyWeight2), inv = cv::v_setall_f32(g.inv_area2);
  const cv::v_int32x4 zero = cv::v_setzero_s32();
  int j = j0;
  // Step 2 deinterleaves 8 consecutive columns: the last read is x + b + 1 + 7.
  for (; j + 4 <= j1 && (Step == 1 || j * Step + g.b + 8 < sum_cols); j += 4) {
    const int x = j * Step;
    const cv::v_int32x4 dyy = rect4<Step>(p.yy0, p.yy1, x - g.l + 1, x + g.l) -
                              three * rect4<Step>(p.ym0, p.ym1, x - g.l + 1, x + g.l);
    const cv::v_int32x4 dxx = rect4<Step>(p.xx0, p.xx1, x - g.b, x + g.b + 1) -
                              three * rect4<Step>(p.xx0, p.xx1, x - g.m, x + g.m + 1);
    const cv::v_int32x4 dxy =
        rect4<Step>(p.xy0, p.xy1, x - g.l, x) + rect4<Step>(p.xy2, p.xy3, x + 1, x + g.l + 1) -
        rect4<Step>(p.xy0, p.xy1, x + 1, x + g.l + 1) - rect4<Step>(p.xy2, p.xy3, x - g.l, x);
    const cv::v_float32x4 fxx = cv::v_cvt_f32(dxx), fyy = cv::v_cvt_f32(dyy),
                          fxy = cv::v_cvt_f32(dxy);
    const cv::v_float32x4 d = (fxx * fyy - w * fxy * fxy) * inv;
    cv::v_store(det + j, d);
    const cv::v_int32x4 sign = (dxx + dyy) >= zero;  // all ones where true
    int s[4];
    cv::v_store(s, sign);
    for (int k = 0; k < 4; ++k) lap[j + k] = static_cast<unsigned char>(s[k] & 1);
  }
  return j;
}
#endif

void compute_rows(const cv::Mat& sum, const FilterGeometry& g, ResponseLayer& out, int i0, int i1) {
  const int step = out.step;
  const int j0 = out.valid.x, j1 = out.valid.x + out.valid.width;
  for (int i = i0; i < i1; ++i) {
    float* det = out.det.ptr<float>(i);
    unsigned char* lap = out.laplacian.ptr<unsigned char>(i);
    const RowPtrs p(sum, g, i * step);
    int j = j0;
#if CV_SIMD128
    if (step == 1)
      j = response_row_simd<1>(p, g, j0, j1, sum.cols, det, lap);
    else if (step == 2)
      j = response_row_simd<2>(p, g, j0, j1, sum.cols, det, lap);
#endif
    for (; j < j1; ++j) det[j] = response(p, g, j * step, lap[j]);
  }
}

}  // namespace

int surf_filter_size(int octave, int layer) {
  return 3 * ((2 << octave) * (layer + 1) + 1);
}

void hessian_layer(const cv::Mat& sum, int filter_size, int step, ResponseLayer& out) {
  if (filter_size < 9 || filter_size % 3 != 0 || filter_size % 2 == 0 || step < 1)
    throw std::invalid_argument("hessian_layer: filter size must be an odd multiple of 3 >= 9");
  const int rows = sum.rows - 1, cols = sum.cols - 1;
  const int srows = (rows + step - 1) / step, scols = (cols + step - 1) / step;
  out.filter_size = filter_size;
  out.step = step;
  const FilterGeometry g(filter_size);
  out.det = reuse(out.det_storage, srows, scols, CV_32F);
  out.laplacian = reuse(out.laplacian_storage, srows, scols, CV_8U);
  out.det.setTo(0);
  out.laplacian.setTo(0);
  // A sample at pixel p is valid when p - b >= 0 and p + b + 1 <= size.
  const int first = (g.b + step - 1) / step;
  const int i_end = rows - g.b - 1 >= 0 ? (rows - g.b - 1) / step + 1 : 0;
  const int j_end = cols - g.b - 1 >= 0 ? (cols - g.b - 1) / step + 1 : 0;
  out.valid = cv::Rect(first, first, std::max(0, j_end - first), std::max(0, i_end - first));
  if (out.valid.empty()) {
    out.valid = cv::Rect();
    return;
  }
  const int n = out.valid.height;
  cv::parallel_for_(
      cv::Range(out.valid.y, out.valid.y + n),
      [&](const cv::Range& r) { compute_rows(sum, g, out, r.start, r.end); },
      std::min(static_cast<double>(n), 2.0 * cv::getNumThreads()));  // few stripes: cheap hand-over
}

float hessian_at(const cv::Mat& sum, int filter_size, int x, int y, bool* laplacian) {
  const FilterGeometry g(filter_size);
  const RowPtrs p(sum, g, y);
  unsigned char lap = 0;
  const float r = response(p, g, x, lap);
  if (laplacian) *laplacian = lap != 0;
  return r;
}

}  // namespace sg::features
