// Descriptor matching: nearest neighbours, Lowe's ratio test, cross-check.
//
//   binary (CV_8U) : brute-force Hamming with SIMD popcount (hamming_knn2), or LSH (OpenCV FLANN)
//   float  (CV_32F): brute-force L2 (OpenCV BFMatcher), or a FLANN randomised kd-tree forest
//                    searched best-bin-first (Schwieger, Lerke, Kerekes, "Image-based Target
//                    Detection and Tracking Using Image-assisted Robotic Total Stations", sec. 2.3)
// A DMatch has queryIdx into the first set, trainIdx into the second, distance in the set's norm.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace sg::features {

enum class MatchMethod {
  automatic,    // brute force; LSH / kd-tree when the train set has > large_set_rows rows
  brute_force,  // exact: Hamming (binary) or L2 (float)
  flann,        // approximate: LSH (binary) or kd-tree (float)
};

struct MatchOptions {
  MatchMethod method = MatchMethod::automatic;
  float ratio = 0.8f;       // keep a match when d1 < ratio * d2 (1: no ratio test)
  bool cross_check = true;  // and when it is also the nearest neighbour the other way round
  int large_set_rows = 20000;
  int flann_checks = 64;  // leaves visited by the kd-tree / LSH search
};

// The two nearest train rows of one query (trainIdx -1 where there are fewer).
using Knn2 = std::array<cv::DMatch, 2>;

// Hamming distance of two byte strings (SIMD popcount).
int hamming_distance(const std::uint8_t* a, const std::uint8_t* b, int bytes);

// The Hamming distance when it is at most `bound`; otherwise some value above `bound` (the
// distance of the bytes read when it passed, checked every 16 bytes). A k-nearest search that
// only keeps distances up to its current k-th reads half of a far FREAK row (a random row's 512
// bits differ in ~256; its k-th is ~100) and gets exactly the same neighbours.
int hamming_distance_bounded(const std::uint8_t* a, const std::uint8_t* b, int bytes, int bound);

// Exact two nearest neighbours under Hamming distance for every query row (CV_8U, same width).
// For rows of >= 32 bytes the first 16 bytes (FREAK's coarse 128 bits) are compared first and a
// candidate is dropped as soon as that partial distance cannot beat the current second best.
void hamming_knn2(const cv::Mat& query, const cv::Mat& train, std::vector<Knn2>& out);

// hamming_knn2 plus, in the same pass over the distance matrix, the nearest query row of every
// train row (bwd[j], -1 for an empty query set): the cross-check at the cost of one direction.
void hamming_knn2_cross(const cv::Mat& query, const cv::Mat& train, std::vector<Knn2>& fwd,
                        std::vector<int>& bwd);

// Nearest neighbours with the chosen method and norm (cv::NORM_HAMMING or cv::NORM_L2).
void knn2(const cv::Mat& query, const cv::Mat& train, int norm, const MatchOptions& options,
          std::vector<Knn2>& out);

// Ratio test and (optionally) cross-check of two descriptor sets. Matches sorted by queryIdx.
std::vector<cv::DMatch> match_descriptors(const cv::Mat& d1, const cv::Mat& d2, int norm,
                                          const MatchOptions& options = {});

}  // namespace sg::features
