// Stage 3c of locate: guided matching. A candidate's homography says where each model keypoint
// lies in the image; every image keypoint on the predicted face is matched to the model keypoints
// predicted near it only. On a small or steep face most correct nearest neighbours fail the ratio
// test against the whole model (the table's and the clutter's texture is as close), but few model
// points are predicted near any one place (tuning seeds 7200-7223: 16 correct nearest neighbours
// of 108 keypoints on a 64 deg face, 5 of them passed the ratio test).
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "features/matching.hpp"
#include "locate/locate_stages.hpp"

namespace sg::locate {

std::vector<cv::DMatch> guided_matches(const WorkpieceModel& model, const features::Features& image,
                                       const cv::Matx33d& H, const GuidedOptions& o) {
  std::vector<cv::DMatch> out;
  if (image.keypoints.empty() || model.size() == 0 || image.descriptors.empty()) return out;
  const std::vector<cv::Point2f> outline = face_outline(model, H);
  const double size_px = std::sqrt(std::abs(cv::contourArea(outline)));
  if (!std::isfinite(size_px) || size_px < 4) return out;
  const double radius = std::max(o.min_radius_px, o.radius * size_px);
  // Image pixels per face millimetre at the face centre (the keypoints' size check).
  const cv::Vec3d c0 = H * cv::Vec3d(0, 0, 1), cx = H * cv::Vec3d(1, 0, 1),
                  cy = H * cv::Vec3d(0, 1, 1);
  if (!(c0[2] > 0)) return out;
  const cv::Point2d p0(c0[0] / c0[2], c0[1] / c0[2]);
  const cv::Point2d px(cx[0] / cx[2] - p0.x, cx[1] / cx[2] - p0.y);
  const cv::Point2d py(cy[0] / cy[2] - p0.x, cy[1] / cy[2] - p0.y);
  const double px_per_mm = std::sqrt(std::abs(px.cross(py)));

  // Every model keypoint's predicted image position, bucketed in cells of the search radius.
  const float inv_cell = static_cast<float>(1.0 / radius);
  auto cell_of = [&](float v) { return static_cast<long long>(std::floor(v * inv_cell)); };
  auto cell_key = [](long long ix, long long iy) { return (ix << 32) ^ (iy & 0xffffffffLL); };
  std::vector<cv::Point2f> predicted(static_cast<size_t>(model.size()));
  std::unordered_map<long long, std::vector<int>> cells;
  for (int i = 0; i < model.size(); ++i) {
    const cv::Point3f& q = model.object_points[static_cast<size_t>(i)];
    const cv::Vec3d h = H * cv::Vec3d(1000.0 * q.x, 1000.0 * q.y, 1);
    if (!(h[2] > 0)) continue;
    const cv::Point2f p(static_cast<float>(h[0] / h[2]), static_cast<float>(h[1] / h[2]));
    predicted[static_cast<size_t>(i)] = p;
    cells[cell_key(cell_of(p.x), cell_of(p.y))].push_back(i);
  }
  const double r2 = radius * radius;
  const float same_point_m2 = static_cast<float>(o.same_point_m * o.same_point_m);
  const bool binary = image.descriptors.depth() == CV_8U;
  // Binary descriptors: an absolute bound too (unrelated FREAK descriptors differ in about half
  // of their bits); float ones have no such scale and rely on the ratio alone.
  const double max_bits = o.max_distance * 8.0 * image.descriptors.cols;
  for (int k = 0; k < static_cast<int>(image.keypoints.size()); ++k) {
    const cv::KeyPoint& kp = image.keypoints[static_cast<size_t>(k)];
    if (cv::pointPolygonTest(outline, kp.pt, true) < -radius) continue;
    const cv::Mat d = image.descriptors.row(k);
    int best = -1, second = -1;
    double bd = 1e18, sd = 1e18;
    const long long ix = cell_of(kp.pt.x), iy = cell_of(kp.pt.y);
    for (long long gx = ix - 1; gx <= ix + 1; ++gx)
      for (long long gy = iy - 1; gy <= iy + 1; ++gy) {
        const auto it = cells.find(cell_key(gx, gy));
        if (it == cells.end()) continue;
        for (int i : it->second) {
          const cv::Point2f e = predicted[static_cast<size_t>(i)] - kp.pt;
          if (e.dot(e) > r2) continue;
          // The keypoint's scale as the model predicts it here (the views' tilts and SURF's
          // octave steps leave about a factor of 2 either way).
          const double expect = model.size_mm[static_cast<size_t>(i)] * px_per_mm;
          if (kp.size > o.max_scale_ratio * expect || kp.size * o.max_scale_ratio < expect)
            continue;
          const double dist =
              binary ? features::hamming_distance(d.ptr<std::uint8_t>(),
                                                  model.descriptors.ptr<std::uint8_t>(i),
                                                  image.descriptors.cols)
                     : cv::norm(d, model.descriptors.row(i), cv::NORM_L2);
          if (dist < bd) {
            // The old best becomes the second unless it is the same face point (another view).
            if (best >= 0) {
              const cv::Point3f g = model.object_points[static_cast<size_t>(best)] -
                                    model.object_points[static_cast<size_t>(i)];
              if (g.dot(g) > same_point_m2) {
                second = best;
                sd = bd;
              }
            }
            best = i;
            bd = dist;
          } else if (dist < sd) {
            const cv::Point3f g = model.object_points[static_cast<size_t>(best)] -
                                  model.object_points[static_cast<size_t>(i)];
            if (g.dot(g) > same_point_m2) {
              second = i;
              sd = dist;
            }
          }
        }
      }
    if (best < 0 || (binary && bd > max_bits)) continue;
    if (second >= 0 && !(bd < o.ratio * sd)) continue;
    out.emplace_back(k, best, static_cast<float>(bd));
  }
  return out;
}

}  // namespace sg::locate
