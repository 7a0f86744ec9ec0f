// FREAK, after Alahi, Ortiz, Vandergheynst, "FREAK: Fast Retina Keypoint", CVPR 2012, and
// "Workpiece Recognition and Grasping System Based on Binocular Stereo Vision" sec. 3.2 (eqs. 3-5).
//
//   freak_pattern()          the retina sampling pattern: 43 receptive fields on 7 rings of 6
//                            (alternate rings turned by 30 degrees) plus the centre; the field
//                            size grows with the distance from the centre
//   freak_field_means()      smoothed intensity of every field (box mean of side ~2 sigma on the
//                            integral image) for a keypoint, pattern turned by an angle
//   freak_orientation()      eq. 3 over 45 long, centre-symmetric pairs
//   freak_bits()             eqs. 4-5: bit a = [I(P_a^r1) > I(P_a^r2)] over the 512 learned pairs
//   describe_freak()         all of the above for a set of keypoints -> 64-byte rows (CV_8U)
//
// The 512 pairs (freak_pairs.cpp) are learned by tools/freak-train (greedy selection of
// uncorrelated, high-variance pairs, sorted coarse-to-fine), so the first 128 bits (16 bytes) carry
// the coarse outer fields and make a good early-exit test when matching ("saccadic" search).
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace sg::features {

inline constexpr int kFreakFields = 43;
inline constexpr int kFreakPairs = 512;
inline constexpr int kFreakBytes = kFreakPairs / 8;
inline constexpr int kFreakCoarseBytes = 16;  // the first 128 bits
inline constexpr int kFreakOrientationPairs = 45;

struct FreakPattern {
  // Field centres and smoothing sigmas in units of the pattern radius (outer ring at radius 1).
  std::array<cv::Point2f, kFreakFields> centre;
  std::array<float, kFreakFields> sigma;
  // The centre-symmetric pairs used for the orientation (eq. 3).
  std::array<std::array<std::uint8_t, 2>, kFreakOrientationPairs> orientation_pairs;
};

const FreakPattern& freak_pattern();

// The learned pair table: bit a compares fields freak_pairs()[a][0] and [a][1].
const std::array<std::array<std::uint8_t, 2>, kFreakPairs>& freak_pairs();

struct FreakOptions {
  float pattern_scale = 10.f;  // outer ring radius in units of the SURF scale s = 1.2 size / 9
  bool orientation = true;     // false: upright (pattern not turned)
};

// Pattern radius in pixels for a keypoint.
float freak_radius(const cv::KeyPoint& kp, const FreakOptions& options);

// Means of the 43 fields of the pattern of radius `radius_px` centred at kp.pt and turned by
// `angle_rad` (clockwise on screen, like cv::KeyPoint::angle). Boxes are clipped to the image.
void freak_field_means(const cv::Mat& sum, cv::Point2f centre, float radius_px, float angle_rad,
                       float means[kFreakFields]);

// Eq. 3: the angle (radians, OpenCV convention) of the mean of the pair gradients.
float freak_orientation(const float means[kFreakFields]);

// Eqs. 4-5: the 512-bit string into 64 bytes, bit a at byte a / 8, bit a % 8 (LSB first).
void freak_bits(const float means[kFreakFields], std::uint8_t out[kFreakBytes]);

// FREAK descriptors of all keypoints (CV_8U, 64 bytes a row); sets kp.angle (degrees) when
// options.orientation, else 0. `sum` is the integral image of the image. No keypoint is dropped.
void describe_freak(const cv::Mat& sum, std::vector<cv::KeyPoint>& keypoints,
                    const FreakOptions& options, cv::Mat& descriptors);

}  // namespace sg::features
