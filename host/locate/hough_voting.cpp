// Stage 3a of locate: candidate instances of the face by a generalised Hough transform over
// centre, scale and rotation (Lowe, "Distinctive Image Features from Scale-Invariant
// Keypoints", IJCV 2004, sec. 7.3).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "locate/locate_stages.hpp"

namespace sg::locate {

namespace {

// One match's prediction of the face in the image: centre (px), log2 scale (px per face mm) and
// rotation (rad), from the model keypoint's frame (centre offset, size in mm) and the image
// keypoint's position, size and angle.
struct Vote {
  double x, y, log_scale, angle;
};

Vote predict(const WorkpieceModel& model, const cv::KeyPoint& img, int model_index) {
  const cv::KeyPoint& mk = model.keypoints[static_cast<size_t>(model_index)];
  const cv::Point2f v = model.centre_offsets[static_cast<size_t>(model_index)];
  const double a = img.angle * CV_PI / 180.0, ca = std::cos(a), sa = std::sin(a);
  const double s = img.size;
  Vote out;
  out.x = img.pt.x + s * (ca * v.x - sa * v.y);
  out.y = img.pt.y + s * (sa * v.x + ca * v.y);
  out.log_scale =
      std::log2(img.size / std::max(1e-3f, model.size_mm[static_cast<size_t>(model_index)]));
  out.angle = (img.angle - mk.angle) * CV_PI / 180.0;
  return out;
}

}  // namespace

std::vector<std::vector<int>> hough_clusters(const WorkpieceModel& model,
                                             const features::Features& image,
                                             const std::vector<cv::DMatch>& matches,
                                             const RecogniseOptions& o) {
  const double diag_mm = 1000.0 * std::hypot(model.face_width, model.face_height);
  const double angle_bin = o.hough_angle_deg * CV_PI / 180.0;
  std::unordered_map<uint64_t, std::vector<int>> bins;
  bins.reserve(matches.size() * 16);
  for (size_t i = 0; i < matches.size(); ++i) {
    const Vote v = predict(model, image.keypoints[static_cast<size_t>(matches[i].queryIdx)],
                           matches[i].trainIdx);
    const double fs = v.log_scale / o.hough_log_scale;
    const int s0 = static_cast<int>(std::floor(fs));
    const int s1 = fs - s0 < 0.5 ? s0 - 1 : s0 + 1;
    for (int sb : {s0, s1}) {
      // Position bins sized for the face at this scale bin's centre.
      const double px = o.hough_position * diag_mm * std::exp2((sb + 0.5) * o.hough_log_scale);
      const double fx = v.x / px, fy = v.y / px;
      const double fa = std::remainder(v.angle, 2 * CV_PI) / angle_bin;
      const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
      const int a0 = static_cast<int>(std::floor(fa));
      const int x1 = fx - x0 < 0.5 ? x0 - 1 : x0 + 1, y1 = fy - y0 < 0.5 ? y0 - 1 : y0 + 1;
      const int a1 = fa - a0 < 0.5 ? a0 - 1 : a0 + 1;
      const int na = static_cast<int>(std::lround(2 * CV_PI / angle_bin));
      for (int xb : {x0, x1})
        for (int yb : {y0, y1})
          for (int ab : {a0, a1}) {
            const int aw = ((ab % na) + na) % na;
            const uint64_t key = (static_cast<uint64_t>(static_cast<uint16_t>(xb)) << 48) |
                                 (static_cast<uint64_t>(static_cast<uint16_t>(yb)) << 32) |
                                 (static_cast<uint64_t>(static_cast<uint16_t>(sb)) << 16) |
                                 static_cast<uint64_t>(static_cast<uint16_t>(aw));
            bins[key].push_back(static_cast<int>(i));
          }
    }
  }
  std::vector<std::vector<int>> out;
  for (auto& [key, members] : bins) {
    (void)key;
    // A model face point seen in several views votes once.
    std::vector<int> uniq;
    for (int i : members) {
      bool dup = false;
      for (int j : uniq)
        dup = dup ||
              matches[static_cast<size_t>(j)].queryIdx == matches[static_cast<size_t>(i)].queryIdx;
      if (!dup) uniq.push_back(i);
    }
    if (static_cast<int>(uniq.size()) >= o.min_votes) out.push_back(std::move(uniq));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.size() != b.size() ? a.size() > b.size() : a < b;
  });
  return out;
}

}  // namespace sg::locate
