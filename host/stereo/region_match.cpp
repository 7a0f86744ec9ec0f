#include "stereo/region_match.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace sg::stereo {

const char* to_string(RegionStatus s) {
  switch (s) {
    case RegionStatus::ok:
      return "ok";
    case RegionStatus::border:
      return "border";
    case RegionStatus::flat:
      return "flat";
    case RegionStatus::low_score:
      return "low_score";
    case RegionStatus::range_edge:
      return "range_edge";
    case RegionStatus::unstable:
      return "unstable";
    case RegionStatus::left_right:
      return "left_right";
    case RegionStatus::depth_edge:
      return "depth_edge";
  }
  return "?";
}

namespace {

cv::Mat to_float_grey(const cv::Mat& img) {
  cv::Mat g;
  if (img.channels() == 3)
    cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
  else if (img.channels() == 4)
    cv::cvtColor(img, g, cv::COLOR_BGRA2GRAY);
  else
    g = img;
  cv::Mat f;
  g.convertTo(f, CV_32F);
  return f;
}

struct Peak {
  bool found = false;
  bool at_edge = false;
  double disparity = 0;
  double score = 0;
  double second = -1;
  double curvature = 0;  // -d2(score)/dd2 at the peak (per px^2)
};

// ZNCC of `templ` (win x win) with each of the n windows of `strip` (win x (n - 1 + win)), what
// cv::matchTemplate's TM_CCOEFF_NORMED gives, computed directly: for one row of windows its
// set-up costs more than the sums (0 where a window or the template has no variance).
void zncc_row(const cv::Mat& strip, const cv::Mat& templ, int n, std::vector<float>& out) {
  const int win = templ.rows;
  const double npix = double(win) * win;
  double tsum = 0, tsq = 0;
  for (int r = 0; r < win; ++r)
    for (int c = 0; c < win; ++c) {
      const double t = templ.at<float>(r, c);
      tsum += t;
      tsq += t * t;
    }
  const double tmean = tsum / npix, tnorm = std::sqrt(std::max(0.0, tsq - tsum * tmean));
  // Column sums of the strip, then windows by a running sum.
  const int cols = strip.cols;
  std::vector<double> cs(static_cast<size_t>(cols), 0.0), cq(static_cast<size_t>(cols), 0.0);
  for (int r = 0; r < win; ++r) {
    const float* row = strip.ptr<float>(r);
    for (int c = 0; c < cols; ++c) {
      cs[static_cast<size_t>(c)] += row[c];
      cq[static_cast<size_t>(c)] += double(row[c]) * row[c];
    }
  }
  out.assign(static_cast<size_t>(n), 0.f);
  double ws = 0, wq = 0;
  for (int c = 0; c < win; ++c) {
    ws += cs[static_cast<size_t>(c)];
    wq += cq[static_cast<size_t>(c)];
  }
  for (int i = 0; i < n; ++i) {
    if (i > 0) {
      ws += cs[static_cast<size_t>(i + win - 1)] - cs[static_cast<size_t>(i - 1)];
      wq += cq[static_cast<size_t>(i + win - 1)] - cq[static_cast<size_t>(i - 1)];
    }
    double cross = 0;
    for (int r = 0; r < win; ++r) {
      const float* t = templ.ptr<float>(r);
      const float* w = strip.ptr<float>(r) + i;
      for (int c = 0; c < win; ++c) cross += double(t[c]) * w[c];
    }
    const double wvar = wq - ws * ws / npix;
    const double den = std::sqrt(std::max(0.0, wvar)) * tnorm;
    out[static_cast<size_t>(i)] = den > 1e-9 ? static_cast<float>((cross - tmean * ws) / den) : 0.f;
  }
}

// Searches along the row of `pt` in `search`, for the window of `templ_img` around `pt`.
// dir = +1: candidates x = pt.x - d (left -> right); dir = -1: x = pt.x + d (right -> left).
Peak search_row(const cv::Mat& templ_img, const cv::Mat& search, cv::Point2f pt, double dlo,
                double dhi, int dir, int h, double* templ_std) {
  Peak pk;
  const int win = 2 * h + 1;
  // Keep candidates whose window is inside the image.
  const double xmin = h, xmax = search.cols - 1 - h;
  if (dir > 0) {
    dlo = std::max(dlo, pt.x - xmax);
    dhi = std::min(dhi, pt.x - xmin);
  } else {
    dlo = std::max(dlo, xmin - pt.x);
    dhi = std::min(dhi, xmax - pt.x);
  }
  const int n = static_cast<int>(std::floor(dhi - dlo)) + 1;
  if (n < 3) return pk;
  dhi = dlo + (n - 1);
  cv::Mat templ, strip;
  cv::getRectSubPix(templ_img, {win, win}, pt, templ);
  if (templ_std) {
    cv::Scalar mean, sd;
    cv::meanStdDev(templ, mean, sd);
    *templ_std = sd[0];
  }
  const float cx = static_cast<float>(pt.x - dir * (dlo + dhi) / 2.0);
  cv::getRectSubPix(search, {n - 1 + win, win}, {cx, pt.y}, strip);
  std::vector<float> res;
  zncc_row(strip, templ, n, res);
  const float* s = res.data();
  int k = 0;
  for (int i = 1; i < n; ++i)
    if (s[i] > s[k]) k = i;
  if (!std::isfinite(s[k])) return pk;
  pk.found = true;
  pk.score = s[k];
  for (int i = 0; i < n; ++i)
    if (std::abs(i - k) > 2 && std::isfinite(s[i])) pk.second = std::max(pk.second, double(s[i]));
  if (k == 0 || k == n - 1) {
    pk.at_edge = true;
    return pk;
  }
  const double a = s[k - 1], b = s[k], c = s[k + 1];
  const double den = a - 2 * b + c;
  const double delta = den < 0 ? std::clamp(0.5 * (a - c) / den, -0.5, 0.5) : 0.0;
  pk.curvature = -den;
  const double kk = k + delta;
  pk.disparity = dir > 0 ? dhi - kk : dlo + kk;
  return pk;
}

}  // namespace

RegionMatcher::RegionMatcher(const cv::Mat& left, const cv::Mat& right, RegionMatchOptions options)
    : left_(to_float_grey(left)), right_(to_float_grey(right)), opt_(options) {
  if (left.size() != right.size())
    throw std::invalid_argument("region matching: left and right images differ in size");
  if (opt_.half_window < 1) throw std::invalid_argument("region matching: half_window < 1");
}

RegionMatch RegionMatcher::match(cv::Point2f left) const {
  return match_range(left, opt_.min_disparity, opt_.max_disparity);
}

RegionMatch RegionMatcher::match(cv::Point2f left, double disparity_guess) const {
  return match_range(left, std::max(opt_.min_disparity, disparity_guess - opt_.search_radius),
                     std::min(opt_.max_disparity, disparity_guess + opt_.search_radius));
}

RegionMatch RegionMatcher::match_between(cv::Point2f left, double dlo, double dhi) const {
  return match_range(left, std::max(opt_.min_disparity, dlo), std::min(opt_.max_disparity, dhi));
}

// The four windows shifted by edge_shift px left, right, up and down from the point, each searched
// around the disparity found: at a depth edge one of them lies mostly on the other surface and
// finds its disparity (or none near d). Windows that leave the image, are flat or match poorly
// (occluded background) say nothing.
bool RegionMatcher::shifted_windows_agree(cv::Point2f pt, double d) const {
  const int h = opt_.half_window;
  const float s = static_cast<float>(opt_.edge_shift);
  const double r = std::max(2.0, opt_.edge_tolerance + 1.0);
  for (const cv::Point2f o :
       {cv::Point2f(-s, 0), cv::Point2f(s, 0), cv::Point2f(0, -s), cv::Point2f(0, s)}) {
    const cv::Point2f q = pt + o;
    if (q.x < h || q.y < h || q.x > left_.cols - 1 - h || q.y > left_.rows - 1 - h) continue;
    double sd = 0;
    const Peak p = search_row(left_, right_, q, std::max(opt_.min_disparity, d - r),
                              std::min(opt_.max_disparity, d + r), +1, h, &sd);
    if (!p.found || sd < opt_.min_texture || p.score < opt_.min_score) continue;
    if (p.at_edge || std::abs(p.disparity - d) > opt_.edge_tolerance) return false;
  }
  return true;
}

RegionMatch RegionMatcher::match_range(cv::Point2f pt, double dlo, double dhi) const {
  RegionMatch m;
  m.left = pt;
  const int h = opt_.half_window;
  if (pt.x < h || pt.y < h || pt.x > left_.cols - 1 - h || pt.y > left_.rows - 1 - h) return m;
  double sd = 0;
  const Peak fwd = search_row(left_, right_, pt, dlo, dhi, +1, h, &sd);
  if (!fwd.found) return m;
  if (sd < opt_.min_texture) {
    m.status = RegionStatus::flat;
    return m;
  }
  m.score = fwd.score;
  if (fwd.score < opt_.min_score) {
    m.status = RegionStatus::low_score;
    return m;
  }
  if (fwd.at_edge) {
    m.status = RegionStatus::range_edge;
    return m;
  }
  m.disparity = fwd.disparity;
  m.xr = pt.x - fwd.disparity;
  if (opt_.stability_half_window > 0 && opt_.stability_half_window != h) {
    const Peak small =
        search_row(left_, right_, pt, dlo, dhi, +1, opt_.stability_half_window, nullptr);
    if (!small.found || small.at_edge || small.score < opt_.min_score ||
        std::abs(small.disparity - fwd.disparity) > opt_.stability_tolerance) {
      m.status = RegionStatus::unstable;
      return m;
    }
  }
  if (opt_.edge_shift > 0 && !shifted_windows_agree(pt, fwd.disparity)) {
    m.status = RegionStatus::depth_edge;
    return m;
  }
  const Peak back =
      search_row(right_, left_, {static_cast<float>(m.xr), pt.y}, dlo, dhi, -1, h, nullptr);
  if (!back.found || back.at_edge || std::abs(back.disparity - fwd.disparity) > opt_.lr_tolerance) {
    m.status = RegionStatus::left_right;
    return m;
  }
  const double margin =
      fwd.second < 0 ? 1.0 : (fwd.score - fwd.second) / std::max(1e-6, 1.0 - fwd.second);
  m.confidence = std::clamp(fwd.score, 0.0, 1.0) * std::clamp(margin, 0.0, 1.0);
  const double npix = double(2 * h + 1) * (2 * h + 1);
  const double noise =
      fwd.curvature > 1e-9 ? 2.0 * std::max(1.0 - fwd.score, 1e-4) / (npix * fwd.curvature) : 1.0;
  m.disparity_sigma = std::sqrt(noise + opt_.interpolation_sigma * opt_.interpolation_sigma);
  m.status = RegionStatus::ok;
  return m;
}

}  // namespace sg::stereo
