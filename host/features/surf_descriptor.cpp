// SURF orientation assignment and the 64/128-D descriptor (Bay et al. 2008, sec. 4).
#include <array>
#include <cmath>
#include <vector>

#include "features/haar.hpp"
#include "features/surf.hpp"

namespace sg::features {
namespace {

constexpr float kPi = 3.14159265358979f;

// Samples every s/sub within radius 6s (units of s), Gaussian weight sigma 2s. The paper samples
// every s; at small scales (s of 1-3 px) half-s sampling averages out the rounding of the sample
// positions to pixels, so orientation_samples() uses it below s = 3 px.
struct OrientationSamples {
  std::vector<cv::Point2f> offset;
  std::vector<float> weight;
  explicit OrientationSamples(int sub) {
    constexpr float kSigma = 2.f;
    const int n = 6 * sub;
    for (int j = -n; j <= n; ++j)
      for (int i = -n; i <= n; ++i)
        if (i * i + j * j <= n * n) {
          const float x = static_cast<float>(i) / sub, y = static_cast<float>(j) / sub;
          offset.emplace_back(x, y);
          weight.push_back(std::exp(-(x * x + y * y) / (2.f * kSigma * kSigma)));
        }
  }
};

// 20 x 20 samples of the descriptor window (units of s) and their Gaussian weights (sigma 3.3).
struct DescriptorSamples {
  std::array<float, 20> pos;
  std::array<float, 400> weight;
  DescriptorSamples() {
    for (int a = 0; a < 20; ++a) pos[a] = static_cast<float>(a) - 9.5f;
    for (int b = 0; b < 20; ++b)
      for (int a = 0; a < 20; ++a)
        weight[b * 20 + a] = std::exp(-(pos[a] * pos[a] + pos[b] * pos[b]) / (2.f * 3.3f * 3.3f));
  }
};

const OrientationSamples& orientation_samples(float s) {
  static const OrientationSamples fine(2), coarse(1);
  return s < 3.f ? fine : coarse;
}
const DescriptorSamples& descriptor_samples() {
  static const DescriptorSamples s;
  return s;
}

void describe_one(const cv::Mat& sum, const cv::KeyPoint& kp, bool extended, float* out) {
  const DescriptorSamples& t = descriptor_samples();
  const float s = detail::surf_scale(kp);
  const int k = std::max(1, cvRound(s));
  const float theta = kp.angle < 0 ? 0.f : kp.angle * kPi / 180.f;
  const float c = std::cos(theta), sn = std::sin(theta);
  const int dims = extended ? 128 : 64;
  std::fill(out, out + dims, 0.f);
  for (int b = 0; b < 20; ++b) {
    const float v = t.pos[b] * s;
    for (int a = 0; a < 20; ++a) {
      const float u = t.pos[a] * s;
      const int px = cvFloor(kp.pt.x + u * c - v * sn + 1.f);  // the corner nearest p + 0.5
      const int py = cvFloor(kp.pt.y + u * sn + v * c + 1.f);  // the corner nearest p + 0.5
      float dx, dy;
      detail::haar(sum, px, py, k, dx, dy);
      const float w = t.weight[b * 20 + a];
      const float du = w * (dx * c + dy * sn), dv = w * (-dx * sn + dy * c);
      const int cell = (b / 5) * 4 + a / 5;
      if (!extended) {
        float* o = out + cell * 4;
        o[0] += du;
        o[1] += dv;
        o[2] += std::abs(du);
        o[3] += std::abs(dv);
      } else {
        float* o = out + cell * 8;
        if (dv >= 0) {
          o[0] += du;
          o[1] += std::abs(du);
        } else {
          o[2] += du;
          o[3] += std::abs(du);
        }
        if (du >= 0) {
          o[4] += dv;
          o[5] += std::abs(dv);
        } else {
          o[6] += dv;
          o[7] += std::abs(dv);
        }
      }
    }
  }
  float n2 = 0.f;
  for (int i = 0; i < dims; ++i) n2 += out[i] * out[i];
  if (n2 > 0.f) {
    const float inv = 1.f / std::sqrt(n2);
    for (int i = 0; i < dims; ++i) out[i] *= inv;
  }
}

}  // namespace

float surf_orientation(const cv::Mat& sum, const cv::KeyPoint& kp) {
  constexpr int kBins = 180;   // 2 degrees each
  constexpr int kWindow = 30;  // pi / 3
  const float s = detail::surf_scale(kp);
  const OrientationSamples& t = orientation_samples(s);
  const int k = std::max(1, cvRound(2.f * s));
  std::array<float, kBins> bx{}, by{};
  for (size_t n = 0; n < t.offset.size(); ++n) {
    const int px = cvFloor(kp.pt.x + t.offset[n].x * s + 1.f);  // the corner nearest p + 0.5
    const int py = cvFloor(kp.pt.y + t.offset[n].y * s + 1.f);  // the corner nearest p + 0.5
    float dx, dy;
    detail::haar(sum, px, py, k, dx, dy);
    if (dx == 0.f && dy == 0.f) continue;
    dx *= t.weight[n];
    dy *= t.weight[n];
    const int bin = static_cast<int>(cv::fastAtan2(dy, dx) * (kBins / 360.f)) % kBins;
    bx[bin] += dx;
    by[bin] += dy;
  }
  float sx = 0.f, sy = 0.f;
  for (int b = 0; b < kWindow; ++b) {
    sx += bx[b];
    sy += by[b];
  }
  float best = -1.f, best_x = 0.f, best_y = 0.f;
  for (int start = 0; start < kBins; ++start) {
    const float m = sx * sx + sy * sy;
    if (m > best) {
      best = m;
      best_x = sx;
      best_y = sy;
    }
    const int out = start, in = (start + kWindow) % kBins;
    sx += bx[in] - bx[out];
    sy += by[in] - by[out];
  }
  if (best <= 0.f) return 0.f;
  return cv::fastAtan2(best_y, best_x);
}

void assign_surf_orientations(const cv::Mat& sum, std::vector<cv::KeyPoint>& keypoints) {
  cv::parallel_for_(
      cv::Range(0, static_cast<int>(keypoints.size())),
      [&](const cv::Range& r) {
        for (int i = r.start; i < r.end; ++i)
          keypoints[i].angle = surf_orientation(sum, keypoints[i]);
      },
      std::max(1.0, keypoints.size() / 64.0));
}

void describe_surf(const cv::Mat& sum, const std::vector<cv::KeyPoint>& keypoints, bool extended,
                   cv::Mat& descriptors) {
  const int n = static_cast<int>(keypoints.size());
  descriptors.create(n, extended ? 128 : 64, CV_32F);
  cv::parallel_for_(
      cv::Range(0, n),
      [&](const cv::Range& r) {
        for (int i = r.start; i < r.end; ++i)
          describe_one(sum, keypoints[i], extended, descriptors.ptr<float>(i));
      },
      std::max(1.0, n / 64.0));
}

}  // namespace sg::features
