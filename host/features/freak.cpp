// FREAK: retina pattern, field means, orientation and the binary string.
#include "features/freak.hpp"

#include <algorithm>
#include <cmath>

#include "features/haar.hpp"
#include "features/integral_image.hpp"

namespace sg::features {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr int kRings = 7;
constexpr int kPerRing = 6;
// Ring radii (outer to inner), shrinking geometrically, and the field sigma relative to its ring
// radius: neighbouring fields on a ring (spaced by one radius) and on adjacent rings overlap.
constexpr std::array<float, kRings> kRingRadius = {1.f, 0.72f, 0.52f, 0.37f, 0.265f, 0.19f, 0.13f};
constexpr float kSigmaPerRadius = 0.42f;
constexpr float kCentreSigma = 0.045f;

FreakPattern build_pattern() {
  FreakPattern p{};
  for (int r = 0; r < kRings; ++r)
    for (int k = 0; k < kPerRing; ++k) {
      const float a = (static_cast<float>(k) + (r % 2 ? 0.5f : 0.f)) * 2.f * kPi / kPerRing;
      p.centre[r * kPerRing + k] =
          cv::Point2f(kRingRadius[r] * std::cos(a), kRingRadius[r] * std::sin(a));
      p.sigma[r * kPerRing + k] = kSigmaPerRadius * kRingRadius[r];
    }
  p.centre[kFreakFields - 1] = cv::Point2f(0.f, 0.f);
  p.sigma[kFreakFields - 1] = kCentreSigma;
  // Orientation pairs: on each of the 5 outer rings, the 3 opposite pairs (180 degrees) and the 6
  // pairs 120 degrees apart: long baselines, symmetric about the centre.
  int n = 0;
  for (int r = 0; r < 5; ++r)
    for (int i = 0; i < kPerRing; ++i)
      for (int j = i + 1; j < kPerRing; ++j) {
        const int d = j - i;
        if (d == 2 || d == 3 || d == 4)
          p.orientation_pairs[n++] = {static_cast<std::uint8_t>(r * kPerRing + i),
                                      static_cast<std::uint8_t>(r * kPerRing + j)};
      }
  return p;
}

}  // namespace

const FreakPattern& freak_pattern() {
  static const FreakPattern p = build_pattern();
  return p;
}

float freak_radius(const cv::KeyPoint& kp, const FreakOptions& options) {
  return options.pattern_scale * detail::surf_scale(kp);
}

void freak_field_means(const cv::Mat& sum, cv::Point2f centre, float radius_px, float angle_rad,
                       float means[kFreakFields]) {
  const FreakPattern& p = freak_pattern();
  const float c = std::cos(angle_rad) * radius_px, s = std::sin(angle_rad) * radius_px;
  const int rows = sum.rows - 1, cols = sum.cols - 1;
  for (int f = 0; f < kFreakFields; ++f) {
    const cv::Point2f q = p.centre[f];
    const float fx = centre.x + q.x * c - q.y * s;
    const float fy = centre.y + q.x * s + q.y * c;
    const int h = static_cast<int>(p.sigma[f] * radius_px + 0.5f);  // box half side
    const int x = cvFloor(fx + 0.5f), y = cvFloor(fy + 0.5f);
    const int x0 = x - h, y0 = y - h, x1 = x + h + 1, y1 = y + h + 1;
    if (x0 >= 0 && y0 >= 0 && x1 <= cols && y1 <= rows) {
      const float inv = 1.f / static_cast<float>((2 * h + 1) * (2 * h + 1));
      means[f] = static_cast<float>(box_sum(sum, y0, x0, y1, x1)) * inv;
    } else {
      int area = 0;
      const int v = box_sum_clipped(sum, y0, x0, y1, x1, area);
      if (area > 0) {
        means[f] = static_cast<float>(v) / static_cast<float>(area);
      } else {  // the whole box is outside: use the nearest pixel
        const int cx = std::clamp(x, 0, cols - 1), cy = std::clamp(y, 0, rows - 1);
        means[f] = static_cast<float>(box_sum(sum, cy, cx, cy + 1, cx + 1));
      }
    }
  }
}

float freak_orientation(const float means[kFreakFields]) {
  const FreakPattern& p = freak_pattern();
  float ox = 0.f, oy = 0.f;
  for (const auto& pr : p.orientation_pairs) {
    const cv::Point2f d = p.centre[pr[0]] - p.centre[pr[1]];
    const float inv = 1.f / std::sqrt(d.x * d.x + d.y * d.y);
    const float g = (means[pr[0]] - means[pr[1]]) * inv;
    ox += g * d.x;
    oy += g * d.y;
  }
  return std::atan2(oy, ox);  // the 1/M factor does not change the direction
}

void freak_bits(const float means[kFreakFields], std::uint8_t out[kFreakBytes]) {
  const auto& pairs = freak_pairs();
  for (int byte = 0; byte < kFreakBytes; ++byte) {
    unsigned v = 0;
    for (int b = 0; b < 8; ++b) {
      const auto& pr = pairs[byte * 8 + b];
      v |= static_cast<unsigned>(means[pr[0]] > means[pr[1]]) << b;
    }
    out[byte] = static_cast<std::uint8_t>(v);
  }
}

void describe_freak(const cv::Mat& sum, std::vector<cv::KeyPoint>& keypoints,
                    const FreakOptions& options, cv::Mat& descriptors) {
  const int n = static_cast<int>(keypoints.size());
  descriptors.create(n, kFreakBytes, CV_8U);
  cv::parallel_for_(
      cv::Range(0, n),
      [&](const cv::Range& r) {
        float means[kFreakFields];
        for (int i = r.start; i < r.end; ++i) {
          cv::KeyPoint& kp = keypoints[i];
          const float radius = freak_radius(kp, options);
          float angle = 0.f;
          if (options.orientation) {
            freak_field_means(sum, kp.pt, radius, 0.f, means);
            angle = freak_orientation(means);
            freak_field_means(sum, kp.pt, radius, angle, means);
          } else {
            freak_field_means(sum, kp.pt, radius, 0.f, means);
          }
          float deg = angle * 180.f / kPi;
          if (deg < 0.f) deg += 360.f;
          kp.angle = deg >= 360.f ? 0.f : deg;
          freak_bits(means, descriptors.ptr<std::uint8_t>(i));
        }
      },
      std::max(1.0, n / 128.0));
}

}  // namespace sg::features
