// sg-freak-train: learns FREAK's 512 comparison pairs and writes host/features/freak_pairs.cpp.
//
// The procedure of Alahi et al. (2012, sec. 4.2): for every training keypoint, compare the means of
// all 903 pairs of the 43 receptive fields (pattern turned by the FREAK orientation) -> a
// 903-column binary matrix. Sort the columns by variance (mean closest to 0.5 first), then walk
// them greedily and keep a column when its absolute correlation with every kept column is below a
// threshold; raise the threshold until 512 columns are kept. The kept order (highest variance,
// least redundant first) is the bit order of the descriptor.
//
//   sg-freak-train [--out FILE] [--scales 1,0.75,0.5] [--rotations 4] IMAGE...
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "features/freak.hpp"
#include "features/integral_image.hpp"
#include "features/surf.hpp"

namespace {

using sg::features::kFreakFields;
using sg::features::kFreakPairs;

struct Pair {
  int a, b;
};

std::vector<Pair> all_pairs() {
  std::vector<Pair> p;
  for (int a = 0; a < kFreakFields; ++a)
    for (int b = a + 1; b < kFreakFields; ++b) p.push_back({a, b});
  return p;
}

// One bit column per pair, packed 64 keypoints a word.
struct BitMatrix {
  int rows = 0;
  std::vector<std::vector<std::uint64_t>> col;
  explicit BitMatrix(size_t cols) : col(cols) {}
  void add_row(const std::vector<bool>& bits) {
    if (rows % 64 == 0)
      for (auto& c : col) c.push_back(0);
    for (size_t j = 0; j < bits.size(); ++j)
      if (bits[j]) col[j].back() |= std::uint64_t{1} << (rows % 64);
    ++rows;
  }
  long ones(size_t j) const {
    long n = 0;
    for (auto w : col[j]) n += std::popcount(w);
    return n;
  }
  long both(size_t i, size_t j) const {
    long n = 0;
    for (size_t k = 0; k < col[i].size(); ++k) n += std::popcount(col[i][k] & col[j][k]);
    return n;
  }
};

void add_image(const cv::Mat& gray, const std::vector<Pair>& pairs, BitMatrix& m) {
  sg::features::SurfDetector det;
  std::vector<cv::KeyPoint> kps;
  det.detect(gray, kps);
  const sg::features::FreakOptions opt;
  float means[kFreakFields];
  std::vector<bool> bits(pairs.size());
  for (const cv::KeyPoint& kp : kps) {
    const float r = sg::features::freak_radius(kp, opt);
    sg::features::freak_field_means(det.integral(), kp.pt, r, 0.f, means);
    const float angle = sg::features::freak_orientation(means);
    sg::features::freak_field_means(det.integral(), kp.pt, r, angle, means);
    for (size_t j = 0; j < pairs.size(); ++j) bits[j] = means[pairs[j].a] > means[pairs[j].b];
    m.add_row(bits);
  }
}

std::vector<float> parse_list(const std::string& s) {
  std::vector<float> v;
  std::stringstream ss(s);
  std::string t;
  while (std::getline(ss, t, ',')) v.push_back(std::stof(t));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_path;
  std::vector<float> scales = {1.f, 0.7f, 0.5f};
  int rotations = 4;
  std::vector<std::string> images;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      out_path = argv[++i];
    } else if (a == "--scales" && i + 1 < argc) {
      scales = parse_list(argv[++i]);
    } else if (a == "--rotations" && i + 1 < argc) {
      rotations = std::max(1, std::atoi(argv[++i]));
    } else if (a == "-h" || a == "--help") {
      std::puts("usage: sg-freak-train [--out FILE] [--scales 1,0.7,0.5] [--rotations 4] IMAGE...");
      return 0;
    } else {
      images.push_back(a);
    }
  }
  if (images.empty()) {
    std::fprintf(stderr, "sg-freak-train: no training images given (see --help)\n");
    return 2;
  }
  const std::vector<Pair> pairs = all_pairs();
  BitMatrix m(pairs.size());
  for (const std::string& path : images) {
    const cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (img.empty()) {
      std::fprintf(stderr, "sg-freak-train: cannot read image %s\n", path.c_str());
      return 1;
    }
    for (float s : scales) {
      cv::Mat scaled;
      cv::resize(img, scaled, cv::Size(), s, s, cv::INTER_AREA);
      for (int r = 0; r < rotations; ++r) {
        const double deg = 360.0 * r / rotations + 15.0 * (r % 2);
        const cv::Mat R =
            cv::getRotationMatrix2D(cv::Point2f(scaled.cols / 2.f, scaled.rows / 2.f), deg, 1.0);
        cv::Mat turned;
        cv::warpAffine(scaled, turned, R, scaled.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
        add_image(turned, pairs, m);
      }
    }
  }
  std::fprintf(stderr, "sg-freak-train: %d training keypoints from %zu images\n", m.rows,
               images.size());
  if (m.rows < 1000) {
    std::fprintf(stderr, "sg-freak-train: too few keypoints (%d < 1000)\n", m.rows);
    return 1;
  }
  const double n = m.rows;
  std::vector<double> p(pairs.size());
  for (size_t j = 0; j < pairs.size(); ++j) p[j] = m.ones(j) / n;
  std::vector<size_t> order(pairs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return std::abs(p[a] - 0.5) < std::abs(p[b] - 0.5); });
  auto corr = [&](size_t i, size_t j) {
    const double vi = p[i] * (1 - p[i]), vj = p[j] * (1 - p[j]);
    if (vi <= 0 || vj <= 0) return 1.0;
    return std::abs((m.both(i, j) / n - p[i] * p[j]) / std::sqrt(vi * vj));
  };
  std::vector<size_t> kept;
  double threshold = 0.2;
  for (; threshold <= 1.0001; threshold += 0.01) {
    kept.clear();
    for (size_t j : order) {
      bool ok = true;
      for (size_t k : kept)
        if (corr(j, k) >= threshold) {
          ok = false;
          break;
        }
      if (ok) kept.push_back(j);
      if (kept.size() == static_cast<size_t>(kFreakPairs)) break;
    }
    if (kept.size() == static_cast<size_t>(kFreakPairs)) break;
  }
  if (kept.size() != static_cast<size_t>(kFreakPairs)) {
    std::fprintf(stderr, "sg-freak-train: could not select %d pairs\n", kFreakPairs);
    return 1;
  }
  std::fprintf(stderr, "sg-freak-train: correlation threshold %.2f\n", threshold);
  std::ostringstream o;
  o << "// FREAK comparison pairs, learned by tools/freak-train (do not edit by hand).\n"
    << "// Training: " << m.rows << " SURF keypoints from " << images.size() << " images (scales";
  for (float s : scales) o << ' ' << s;
  o << ", " << rotations << " rotations); correlation threshold " << threshold << ".\n"
    << "// Regenerate: tools/freak-train/regenerate.sh\n"
    << "#include \"features/freak.hpp\"\n\nnamespace sg::features {\n\n"
    << "const std::array<std::array<std::uint8_t, 2>, kFreakPairs>& freak_pairs() {\n"
    << "  static const std::array<std::array<std::uint8_t, 2>, kFreakPairs> pairs = {{\n";
  for (size_t i = 0; i < kept.size(); ++i) {
    const Pair& pr = pairs[kept[i]];
    o << (i % 8 == 0 ? "      " : " ") << '{' << pr.a << ", " << pr.b << '}'
      << (i + 1 < kept.size() ? "," : "") << (i % 8 == 7 ? "\n" : "");
  }
  o << "  }};\n  return pairs;\n}\n\n}  // namespace sg::features\n";
  if (out_path.empty()) {
    std::cout << o.str();
  } else {
    std::ofstream f(out_path);
    f << o.str();
    if (!f) {
      std::fprintf(stderr, "sg-freak-train: cannot write %s\n", out_path.c_str());
      return 1;
    }
  }
  return 0;
}
